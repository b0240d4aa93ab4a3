"""Training sets of the corrective loop (DESIGN §9): round 0's first demonstrations, then
each later round's corrective ones plus a seeded draw, without replacement, from the earlier pool.

The draw is stored in the round record (ids and seed) so a researcher can repeat it exactly;
`draw_earlier` is a pure function of the pool, the count, the seed and the weighting.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from engine.demonstrations import Demonstration
from engine.errors import DemonstrationError
from engine.session.models import Sampling, Session

_SEED_TAGS = {"sample": 1, "train": 2, "evaluate": 3, "demonstrate": 4}
"""Distinct streams derived from one base seed, so the draw, training and simulated
demonstrations of a round never share random numbers."""


def derive_seed(base_seed: int, round_index: int, purpose: str) -> int:
    """A reproducible 31-bit seed for one purpose ('sample', 'train', 'demonstrate') of a round.

    Why: every random choice of a round must be repeatable from the session's one base seed,
    and independent of the others (a new draw must not change the training's noise).
    """
    if purpose not in _SEED_TAGS:
        raise ValueError(f"purpose must be one of {sorted(_SEED_TAGS)}, got {purpose!r}")
    if round_index < 0:
        raise ValueError(f"round_index must be >= 0, got {round_index}")
    if int(base_seed) < 0:  # SeedSequence takes no negatives; abs() would make s and -s equal
        raise ValueError(f"seeds must be whole numbers >= 0, got {base_seed}")
    sequence = np.random.SeedSequence([int(base_seed), round_index, _SEED_TAGS[purpose]])
    return int(sequence.generate_state(1, dtype=np.uint32)[0] >> 1)


@dataclass(frozen=True)
class TrainingDraw:
    """A round's training set: the new demonstrations' ids plus those drawn from earlier rounds.

    `training_set` is `new_ids + sampled_ids`; `sample_seed` is None in round 0 (no draw).
    """

    round_index: int
    new_ids: tuple[str, ...]
    sampled_ids: tuple[str, ...]
    sample_seed: int | None

    @property
    def training_set(self) -> tuple[str, ...]:
        """Every id the round trains on: the new ones first, then the drawn ones."""
        return self.new_ids + self.sampled_ids


def recency_weights(rounds: Sequence[int]) -> np.ndarray:
    """Draw weights favouring recent rounds: a demonstration of round k weighs k + 1.

    Why linear: later demonstrations carry the corrections already asked for, yet round 0's
    must not vanish from the pool (the paper leaves the weighting open as future work).
    """
    weights = np.asarray(rounds, dtype=np.float64) + 1.0
    return weights / weights.sum()


def draw_earlier(
    pool: Sequence[Demonstration],
    count: int,
    seed: int,
    *,
    sampling: Sampling = "uniform",
) -> tuple[str, ...]:
    """`count` ids drawn without replacement from `pool` (all of it if it is smaller).

    Deterministic for `seed`; the ids come in pool order, so the stored draw reads like the
    session. `sampling="recency"` weighs each demonstration by `recency_weights`.
    """
    if count < 0:
        raise ValueError(f"count must be >= 0, got {count}")
    if sampling not in ("uniform", "recency"):
        raise ValueError(f"sampling must be 'uniform' or 'recency', got {sampling!r}")
    ids = [demo.id for demo in pool]
    if len(set(ids)) != len(ids):
        raise ValueError("the pool of earlier demonstrations holds an id twice")
    k = min(count, len(ids))
    if k == 0:
        return ()
    rng = np.random.default_rng(seed)
    p = recency_weights([demo.round for demo in pool]) if sampling == "recency" else None
    chosen = rng.choice(len(ids), size=k, replace=False, p=p)
    return tuple(ids[i] for i in sorted(int(i) for i in chosen))


def training_draw(session: Session, round_index: int) -> TrainingDraw:
    """The training set of round `round_index` of `session`, per its loop settings.

    Round 0: every included game of round 0 (at least `initial_demonstrations`). Round
    r > 0: every included game given for round r (at least `corrective_demonstrations`)
    plus `sampled_demonstrations` drawn from the included games of rounds < r, seeded by
    `derive_seed(loop.seed, r, "sample")`. An excluded game is never drawn (DESIGN §9).

    Raises ValueError when the round's games are not all given yet, and
    `DemonstrationError` when no game of the training set reached the goal (a round never
    trains on nothing but failures).
    """
    loop = session.loop
    given = [demo for demo in session.demonstrations_of_round(round_index) if not demo.excluded]
    needed = loop.initial_demonstrations if round_index == 0 else loop.corrective_demonstrations
    if len(given) < needed:
        raise ValueError(
            f"round {round_index} needs {needed} demonstrations before training; "
            f"{len(given)} given so far (excluded games do not count)"
        )
    new_ids = tuple(demo.id for demo in given)
    if round_index == 0:
        draw = TrainingDraw(0, new_ids, (), None)
    else:
        pool = earlier_pool(session, round_index)
        seed = derive_seed(loop.seed, round_index, "sample")
        sampled = draw_earlier(pool, loop.sampled_demonstrations, seed, sampling=loop.sampling)
        draw = TrainingDraw(round_index, new_ids, sampled, seed)
    if not any(session.demonstration(i).outcome == "goal" for i in draw.training_set):
        raise DemonstrationError(
            f"round {round_index} has no game that reached the goal to learn from: play one "
            "more game that does (a round never trains on failures alone)"
        )
    return draw


def earlier_pool(session: Session, round_index: int) -> list[Demonstration]:
    """The games a corrective round may draw from: included games of earlier rounds."""
    return [d for d in session.demonstrations if d.round < round_index and not d.excluded]


def repeat_draw(session: Session, round_index: int) -> tuple[str, ...]:
    """Redraw round `round_index`'s sample from its stored seed (for audits and tests)."""
    record = session.rounds[round_index]
    if record.sample_seed is None:
        return ()
    pool = earlier_pool(session, round_index)
    return draw_earlier(
        pool,
        session.loop.sampled_demonstrations,
        record.sample_seed,
        sampling=session.loop.sampling,
    )
