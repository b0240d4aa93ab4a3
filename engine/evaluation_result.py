"""Outcome statistics of a policy, sampled (`evaluate_policy`) or exact (dynamic programming),
and the most sampling one evaluation may ask for."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field, model_validator

RATE_SUM_TOLERANCE = 0.005
"""How far from 1 the four outcome rates may sum: half a percentage point, so rates rounded
by hand or by another tool still load, and rates summing to 4 (each shown as 100%) do not."""

MAX_EVALUATION_STEPS = 100_000_000
"""Most episode-steps (episodes x the world's `max_steps`) one sampled evaluation may ask for.

Why: each is within its own limit (10**6 episodes, 10**4 steps), yet a session asking for both
ran the evaluation for hours. Sampling costs about 0.2 us per running episode-step here, so
this bound is at most ~20 s even for a policy that never ends a game (a good one ends most of
them in a few steps); 10**6 episodes of 100 steps still fit. The loop checks `should_stop` at
every step, so the stage stops within one step of 10**6 episodes (~0.2 s) whatever it asked.
"""


def evaluation_work_problem(episodes: int, max_steps: int) -> str | None:
    """Why `episodes` x `max_steps` is too much for one evaluation, or None when it fits."""
    work = episodes * max_steps
    if work <= MAX_EVALUATION_STEPS:
        return None
    return (
        f"{episodes:,} evaluation episodes of up to {max_steps:,} steps is {work:,} "
        f"episode-steps, more than the {MAX_EVALUATION_STEPS:,} one evaluation may sample; "
        "ask for fewer episodes or a lower max_steps"
    )


class EvaluationResult(BaseModel):
    """Mean return and outcome rates of a policy in the world with the ground-truth reward.

    `episodes` is the number of sampled episodes, or 0 for an exact (DP) evaluation.
    The four rates sum to 1.
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    mean_return: float
    win_rate: float = Field(ge=0.0, le=1.0)
    eaten_rate: float = Field(ge=0.0, le=1.0)
    hole_rate: float = Field(ge=0.0, le=1.0)
    timeout_rate: float = Field(ge=0.0, le=1.0)
    episodes: int = Field(ge=0, description="sampled episodes; 0 means computed exactly")

    @model_validator(mode="after")
    def _rates_sum_to_one(self) -> EvaluationResult:
        # Every game ends one of the four ways; rates summing to 4 showed as 100% each.
        total = self.win_rate + self.eaten_rate + self.hole_rate + self.timeout_rate
        if abs(total - 1.0) > RATE_SUM_TOLERANCE:
            raise ValueError(
                f"the four outcome rates sum to {total:.3g}; every game ends one of the four "
                "ways, so they must sum to 1"
            )
        return self
