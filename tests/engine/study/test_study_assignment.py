"""Balanced assignment (DESIGN §15): among the participants the study assigns, the arms never
differ by more than one, at any moment, whatever the order and sizes of the adds."""

from __future__ import annotations

import tempfile
from collections import Counter
from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st
from study_helpers import small_settings

from engine.study import Study
from engine.study.participants import balanced_conditions, block_order

CONDITIONS = ("explained", "shap-only", "none")


def spread(conditions: list[str], arms: tuple[str, ...]) -> int:
    counts = Counter(conditions)
    values = [counts.get(arm, 0) for arm in arms]
    return max(values) - min(values)


@given(
    arms=st.sampled_from([CONDITIONS, ("explained", "none"), ("none",), CONDITIONS[::-1]]),
    seed=st.integers(0, 2**32),
    total=st.integers(1, 40),
)
def test_every_prefix_of_the_balanced_sequence_is_balanced(
    arms: tuple[str, ...], seed: int, total: int
) -> None:
    sequence = balanced_conditions(arms, seed, 0, total)
    for end in range(1, total + 1):
        assert spread(sequence[:end], arms) <= 1
    # Adding in pieces gives the same sequence as adding at once.
    pieces = balanced_conditions(arms, seed, 0, total // 2)
    pieces += balanced_conditions(arms, seed, total // 2, total - total // 2)
    assert pieces == sequence


def test_blocks_hold_every_condition_once_in_seeded_orders() -> None:
    orders = {block_order(CONDITIONS, 7, block) for block in range(30)}
    assert all(sorted(order) == sorted(CONDITIONS) for order in orders)
    assert len(orders) > 1  # the order is drawn, not fixed
    assert block_order(CONDITIONS, 7, 3) == block_order(CONDITIONS, 7, 3)


adds = st.lists(
    st.tuples(st.integers(1, 4), st.one_of(st.none(), st.sampled_from(CONDITIONS))),
    min_size=1,
    max_size=6,
)


@settings(max_examples=25)
@given(steps=adds, seed=st.integers(0, 1000))
def test_interleaved_adds_keep_the_arms_balanced(
    steps: list[tuple[int, str | None]], seed: int
) -> None:
    with tempfile.TemporaryDirectory() as folder:
        study = Study.create(Path(folder) / "s", small_settings(seed=seed))
        for n, condition in steps:
            added = study.add_participants(n, condition)
            assert all(
                new.participant.assigned == ("chosen" if condition else "balanced") for new in added
            )
            if condition is not None:
                assert {new.participant.condition for new in added} == {condition}
            everyone = study.participants()
            balanced = [p.condition for p in everyone if p.assigned == "balanced"]
            assert spread(balanced, CONDITIONS) <= 1
            assert [p.id for p in everyone] == [f"P{i:03d}" for i in range(1, len(everyone) + 1)]
        # Chosen participants never shift the balanced sequence.
        balanced = [p.condition for p in study.participants() if p.assigned == "balanced"]
        assert balanced == balanced_conditions(CONDITIONS, seed, 0, len(balanced))
