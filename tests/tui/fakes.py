"""Test doubles for the TUI: a fast fake round pipeline and sessions built from records.

Why: snapshot and pilot tests must not train (seconds of torch per round, timing noise); the
fake fills a round the way `engine.loop` does, with the exact optimal policy and fixed
numbers, yields the new session like `engine.loop.round_stages`, and honours `should_stop`.
Sessions are immutable: the builders here return new ones.
"""

from __future__ import annotations

import errno
import os
import random
import threading
import time
from collections.abc import Callable, Iterator
from typing import Any

from engine.attribution.types import FeatureSummary
from engine.demonstrations import Demonstration
from engine.errors import Cancelled
from engine.evaluation_result import EvaluationResult
from engine.explanation.checks import check_explanation
from engine.explanation.offline import offline_explanation
from engine.explanation.types import Explanation, Recommendation
from engine.loop.explanation_context import explanation_context
from engine.loop.weights import demonstration_weights
from engine.planning import optimal_policy
from engine.session import RoundRecord, Session, Storage, session_status
from engine.simulation import simulate_demonstrations
from engine.stages import STAGE_WEIGHT, RoundProgress, Stage

FIXED_TIME = "2025-01-01T09:00:00+00:00"


def fixed_clock() -> str:
    """The clock tests inject: snapshots and files show no real time."""
    return FIXED_TIME


SUMMARY = (
    FeatureSummary(
        name="distance_to_goal", mean=-0.8, std=0.4, mean_abs=1.2, direction=-0.9, effect="falls"
    ),
    FeatureSummary(
        name="distance_to_hole", mean=0.1, std=0.2, mean_abs=0.5, direction=0.6, effect="rises"
    ),
    FeatureSummary(
        name="monster_location",
        mean=0.0,
        std=0.1,
        mean_abs=0.05,
        direction=0.1,
        effect="negligible",
    ),
    FeatureSummary(
        name="distance_to_monster",
        mean=-0.2,
        std=0.3,
        mean_abs=0.6,
        direction=-0.5,
        effect="falls",
    ),
    FeatureSummary(
        name="agent_location", mean=0.3, std=0.2, mean_abs=0.4, direction=0.4, effect="rises"
    ),
)

LLM_MARKDOWN = """## What the agent learned
The agent is drawn toward the goal, which is right. It also keeps away from the monster,
which is right too.

## What to change in your games
Keep showing it the way around the monster.
"""
"""A reply of an LLM explainer that misreads the chart (the Shapley values say the agent is
drawn toward the monster): the one way a round shows a contradiction, since the offline
explainer reads its words from the same numbers as the checks."""


def explanation(session: Session, index: int, *, contradiction: bool = False) -> Explanation:
    """Round `index`'s explanation as the pipeline makes it, from the context the pipeline
    gives (`explanation_context`), with the real checks (`engine.explanation.checks`): the
    offline explainer's, or with `contradiction` an LLM reply that contradicts the Shapley
    values."""
    context = explanation_context(session, index)
    if not contradiction:
        return offline_explanation(context)
    claimed = Explanation(
        backend="gemini",
        model="gemini-2.5-flash",
        markdown=LLM_MARKDOWN,
        effects={"distance_to_goal": "falls", "distance_to_monster": "rises"},
        assessments={"distance_to_goal": "right", "distance_to_monster": "right"},
        recommendations=(
            Recommendation(
                feature="distance_to_monster",
                change="farther",
                advice="Keep showing it the way around the monster.",
            ),
        ),
    )
    checks = check_explanation(claimed, SUMMARY, context=context)
    return claimed.model_copy(update={"checks": checks})


def evaluation(win: float) -> EvaluationResult:
    """Fixed outcome rates around a win rate, given as exact figures (episodes 0): the
    results screen judges the agent's standing on exact figures, and re-evaluating the
    fake's optimal policy would contradict the fixed rates."""
    eaten = round((1 - win) * 0.7, 3)
    hole = round((1 - win) * 0.2, 3)
    return EvaluationResult(
        mean_return=round(50 * win - 12, 2),
        win_rate=win,
        eaten_rate=eaten,
        hole_rate=hole,
        timeout_rate=round(1 - win - eaten - hole, 3),
        episodes=0,
    )


def fill_round(
    session: Session, index: int, win: float = 0.52, contradiction: bool = False
) -> Session:
    """`session` with round `index` appended (or completed) as the pipeline would, without
    training."""
    config = session.world.to_config()
    demos = session.demonstrations_of_round(index)
    ids = [d.id for d in demos]
    sampled: list[str] = []
    if index > 0:
        earlier = [d.id for d in session.demonstrations if d.round < index]
        sampled = random.Random(index).sample(earlier, min(10, len(earlier)))
    record = RoundRecord(
        index=index,
        training_set=ids + sampled,
        training_weights=demonstration_weights(
            [session.demonstration(i) for i in ids + sampled], round_index=index
        ),
        sampled_ids=sampled,
        sample_seed=index if index else None,
        seed=index,
        loss_curve=[2.0 / (i + 1) for i in range(20)],
        policy=optimal_policy(config).tolist(),
        training_seconds=1.5,
        evaluation=evaluation(win),
        shap=list(SUMMARY),
        stages_done=["trained", "evaluated", "attributed", "explained"],
    )
    session = session.changed(rounds=[*session.rounds[:index], record])
    told = explanation(session, index, contradiction=contradiction)
    return session.with_round_changes(index, explanation=told)


def add_demonstrations(session: Session, n: int, round_index: int, seed: int = 0) -> Session:
    """`session` with `n` simulated demonstrations for a round (ids continue the session's)."""
    config = session.world.to_config()
    first = len(session.demonstrations)
    demos: list[Demonstration] = simulate_demonstrations(
        config, "naive", n, seed, round=round_index, first_index=first
    )
    demos = [d.model_copy(update={"created_at": FIXED_TIME}) for d in demos]
    return session.changed(demonstrations=[*session.demonstrations, *demos])


def train_progress(done: float, loss: float | None = None) -> RoundProgress:
    """A training event whose overall share is `done` (the fake's bar moves by iterations,
    the whole bar over its iterations, as the snapshots show it)."""
    sample, train = STAGE_WEIGHT[Stage.SAMPLE], STAGE_WEIGHT[Stage.TRAIN]
    fraction = min(max((done - sample) / train, 0.0), 1.0)
    return RoundProgress(Stage.TRAIN, fraction, "Learning", loss)


def fake_round_runner(
    iterations: int = 20,
    delay: float = 0.0,
    gate: threading.Event | None = None,
    win: float = 0.52,
    hold_at: int | None = None,
) -> Callable[..., Iterator[Session]]:
    """A round pipeline that reports `iterations` losses, then yields the filled round.

    `gate` (if given) holds the training stage until it is set, so tests can press keys
    while the worker is running; `hold_at` holds it at that iteration instead of the end.
    """

    def run(
        session: Session,
        *,
        explainer_settings: Any,
        progress: Callable[[RoundProgress], None],
        should_stop: Callable[[], bool],
    ) -> Iterator[Session]:
        index = session_status(session).round
        for i in range(iterations):
            if should_stop():
                raise Cancelled("cancelled")
            progress(train_progress((i + 1) / iterations, 2.0 / (i + 1)))
            if delay:
                time.sleep(delay)
            if gate is not None and i + 1 == (hold_at or iterations):
                while not gate.wait(0.01):
                    if should_stop():
                        raise Cancelled("cancelled")
        for stage in (Stage.EVALUATE, Stage.ATTRIBUTE, Stage.EXPLAIN):
            if should_stop():
                raise Cancelled("cancelled")
            progress(RoundProgress(stage, 1.0, stage.name.lower()))
        yield fill_round(session, index, win=win)  # never mutates `session`, like the engine

    return run


class FullDisk(Storage):
    """Storage whose `write_new` fails with ENOSPC while `full` is True (a disk that filled)."""

    def __init__(self) -> None:
        self.full = False

    def write_new(self, path: Any, data: bytes) -> None:
        """Fail like a full disk, or write normally once space is back."""
        if self.full:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))
        super().write_new(path, data)
