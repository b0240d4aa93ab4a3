"""The one vocabulary of a round's stages, and its progress events (DESIGN §9).

One `Stage` enum names a stage wherever it appears: the pipeline's progress events, the
record's `stages_done`, the training screen. Its values are the words a session file stores,
so files are unchanged. Pydantic-free and import-free on purpose: the app imports it directly
(no mirror type of its own), and its first frame must not wait for the engine's models.
Progress is throttled here, once (`ProgressThrottle`), not again by every listener.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import StrEnum


class Stage(StrEnum):
    """A stage of a round. The member names the work; the value is how a finished one is
    recorded in `RoundRecord.stages_done` ("trained" once `TRAIN` has finished)."""

    SAMPLE = "sampled"
    """Draw the training set (earlier games sampled into a corrective round)."""
    TRAIN = "trained"
    """Learn the reward and plan its policy."""
    EVALUATE = "evaluated"
    """Test the policy on the true reward."""
    ATTRIBUTE = "attributed"
    """Shapley values of the learned reward at the visited states."""
    EXPLAIN = "explained"
    """Ask the explainer what the agent learned and what to change."""
    REVIEW = "reviewed"
    """The demonstrator has read the results (the app's stage, not the pipeline's)."""
    RATE = "rated"
    """The demonstrator has rated the agent and chosen what comes next."""


PIPELINE_STAGES: tuple[Stage, ...] = (
    Stage.SAMPLE,
    Stage.TRAIN,
    Stage.EVALUATE,
    Stage.ATTRIBUTE,
    Stage.EXPLAIN,
)
"""The stages `run_round` computes, in order; `REVIEW` and `RATE` are the demonstrator's."""

STAGE_WEIGHT: dict[Stage, float] = {
    Stage.SAMPLE: 0.02,
    Stage.TRAIN: 0.78,
    Stage.EVALUATE: 0.08,
    Stage.ATTRIBUTE: 0.04,
    Stage.EXPLAIN: 0.08,
}
"""Rough share of a round's time per pipeline stage, for one overall progress bar."""


@dataclass(frozen=True)
class RoundProgress:
    """One progress event of a running round.

    `fraction` is the share of `stage` done (0 at its start, 1 when it finished); `loss` is
    the training loss during `TRAIN`. `overall` is the share of the whole round.
    """

    stage: Stage
    fraction: float
    message: str
    loss: float | None = None

    @property
    def overall(self) -> float:
        """Share of the whole round done, weighting stages by `STAGE_WEIGHT`."""
        before = sum(STAGE_WEIGHT[s] for s in PIPELINE_STAGES[: PIPELINE_STAGES.index(self.stage)])
        return min(1.0, before + STAGE_WEIGHT[self.stage] * self.fraction)


ProgressListener = Callable[[RoundProgress], None]
"""Receives a round's progress events (in the thread the round runs in)."""


@dataclass
class ProgressThrottle:
    """Passes progress events on at most once per `interval` seconds.

    A stage's start and end, and the first event of a new stage, always pass, so a listener
    never misses a stage change or shows a stale "almost done". The one throttle of a round's
    progress: the pipeline applies it and listeners show every event they receive.
    """

    listener: ProgressListener | None
    interval: float
    _last_time: float = field(default=-float("inf"))
    _last_stage: Stage | None = None

    def __call__(
        self, stage: Stage, fraction: float, message: str, loss: float | None = None
    ) -> None:
        """Report `stage` at `fraction` (clamped to 0..1) unless one was passed just now."""
        if self.listener is None:
            return
        now = time.monotonic()
        edge = fraction <= 0.0 or fraction >= 1.0 or stage != self._last_stage
        if not edge and now - self._last_time < self.interval:
            return
        self._last_time, self._last_stage = now, stage
        self.listener(RoundProgress(stage, min(max(fraction, 0.0), 1.0), message, loss))
