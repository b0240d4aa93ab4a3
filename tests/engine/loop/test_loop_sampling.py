"""Training-set draws (DESIGN §9): without replacement, seeded, stored, repeatable."""

from __future__ import annotations

from collections import Counter

import pytest
from loop_helpers import naive_session

from engine.loop.sampling import (
    derive_seed,
    draw_earlier,
    recency_weights,
    repeat_draw,
    training_draw,
)
from engine.session import RoundRecord
from engine.simulation import simulate_demonstrations
from engine.world import WorldConfig

CONFIG = WorldConfig()


def _pool(rounds: list[int]) -> list:
    """One demonstration per entry of `rounds`, ids d000..."""
    demos = simulate_demonstrations(CONFIG, "naive", len(rounds), 0)
    return [d.model_copy(update={"round": r}) for d, r in zip(demos, rounds, strict=True)]


def test_draw_is_without_replacement_and_from_the_pool() -> None:
    pool = _pool([0] * 20)
    for seed in range(50):
        ids = draw_earlier(pool, 10, seed)
        assert len(ids) == 10 == len(set(ids))
        assert set(ids) <= {d.id for d in pool}


def test_draw_is_reproducible_from_its_seed_and_varies_with_it() -> None:
    pool = _pool([0] * 20)
    assert draw_earlier(pool, 10, 7) == draw_earlier(pool, 10, 7)
    assert len({draw_earlier(pool, 10, seed) for seed in range(20)}) > 10


def test_a_small_pool_is_taken_whole() -> None:
    pool = _pool([0] * 4)
    assert draw_earlier(pool, 10, 0) == tuple(d.id for d in pool)
    assert draw_earlier(pool, 0, 0) == ()


def test_recency_draw_favours_later_rounds() -> None:
    pool = _pool([0] * 10 + [3] * 10)
    late = {d.id for d in pool if d.round == 3}
    uniform = Counter(i in late for s in range(300) for i in draw_earlier(pool, 5, s))
    recent = Counter(
        i in late for s in range(300) for i in draw_earlier(pool, 5, s, sampling="recency")
    )
    assert recent[True] > uniform[True] * 1.2
    assert recency_weights([0, 1]).tolist() == pytest.approx([1 / 3, 2 / 3])


def test_bad_arguments_are_refused() -> None:
    with pytest.raises(ValueError, match="count"):
        draw_earlier(_pool([0]), -1, 0)
    with pytest.raises(ValueError, match="sampling"):
        draw_earlier(_pool([0]), 1, 0, sampling="newest")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="purpose"):
        derive_seed(0, 0, "luck")


def test_derived_seeds_differ_by_purpose_and_round() -> None:
    seeds = {derive_seed(0, r, p) for r in range(3) for p in ("sample", "train", "evaluate")}
    assert len(seeds) == 9
    assert derive_seed(5, 2, "train") == derive_seed(5, 2, "train")


def test_round_zero_trains_on_the_first_fifteen() -> None:
    session = naive_session()
    draw = training_draw(session, 0)
    assert draw.training_set == tuple(d.id for d in session.demonstrations[:15])
    assert draw.sampled_ids == () and draw.sample_seed is None


def test_a_corrective_round_is_five_new_plus_ten_earlier_and_repeatable() -> None:
    session = naive_session()
    new = simulate_demonstrations(CONFIG, "optimal", 5, 1, round=1, first_index=15)
    session = session.changed(demonstrations=[*session.demonstrations, *new])
    draw = training_draw(session, 1)
    assert draw.new_ids == tuple(d.id for d in new)
    assert len(draw.sampled_ids) == 10 == len(set(draw.sampled_ids))
    assert set(draw.sampled_ids) <= {d.id for d in session.demonstrations if d.round == 0}
    assert draw.sample_seed == derive_seed(session.loop.seed, 1, "sample")
    # The stored seed repeats the draw exactly.
    session = session.model_copy(
        update={
            "rounds": [
                RoundRecord(index=0),
                RoundRecord(
                    index=1, sampled_ids=list(draw.sampled_ids), sample_seed=draw.sample_seed
                ),
            ]
        }
    )
    assert repeat_draw(session, 1) == draw.sampled_ids


def test_counts_are_settings() -> None:
    session = naive_session()
    session = session.changed(
        loop=session.loop.model_copy(
            update={"corrective_demonstrations": 3, "sampled_demonstrations": 4}
        )
    )
    new = simulate_demonstrations(CONFIG, "optimal", 3, 1, round=1, first_index=15)
    session = session.changed(demonstrations=[*session.demonstrations, *new])
    draw = training_draw(session, 1)
    assert len(draw.new_ids) == 3 and len(draw.sampled_ids) == 4


def test_training_before_all_demonstrations_are_given_is_refused() -> None:
    session = naive_session()
    session = session.changed(demonstrations=session.demonstrations[:8])
    with pytest.raises(ValueError, match="needs 15 demonstrations"):
        training_draw(session, 0)
