"""How much each training game counts (DESIGN §5, §9): `demonstration_weights`.

MaxEnt IRL matches the mix of games it is given and reads every game as intended. People's
games are a mix: careful ones, careless ones, a game that stalled. The `people` learner
therefore weighs a game that did not reach the goal less (`failure_weight`), a corrective
round's own new games more (`recency_weight`: they carry the correction just asked for), and
a game the person excluded not at all. The `paper` learner weighs every game 1.
"""

from __future__ import annotations

from collections.abc import Sequence

from engine.demonstrations import Demonstration
from engine.session.models import Learner

FAILURE_WEIGHT = 0.3
"""Default weight of a game that ended in a hole, caught, or out of moves."""
RECENCY_WEIGHT = 3.0
"""Default weight multiplier of a corrective round's own new games."""


def demonstration_weights(
    demonstrations: Sequence[Demonstration],
    *,
    round_index: int,
    learner: Learner = "people",
    failure_weight: float = FAILURE_WEIGHT,
    recency_weight: float = RECENCY_WEIGHT,
) -> dict[str, float]:
    """The weight of each training game of round `round_index`, id → weight >= 0.

    `people`: 1, times `failure_weight` for a game that did not reach the goal, times
    `recency_weight` for a game given for this round when it is a corrective round
    (round_index > 0); an excluded game weighs 0. `paper`: 1 each (excluded still 0).
    """
    if learner not in ("people", "paper"):
        raise ValueError(f"learner must be 'people' or 'paper', got {learner!r}")
    for name, value in (("failure_weight", failure_weight), ("recency_weight", recency_weight)):
        if not (value >= 0 and value < float("inf")):
            raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
    weights: dict[str, float] = {}
    for demo in demonstrations:
        weight = 1.0
        if demo.excluded:
            weight = 0.0
        elif learner == "people":
            if demo.outcome != "goal":
                weight *= failure_weight
            if round_index > 0 and demo.round == round_index:
                weight *= recency_weight
        weights[demo.id] = weight
    return weights
