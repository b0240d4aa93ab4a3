"""The round pipeline (DESIGN §1, §9): sample → train → evaluate → attribute → explain.

One function, `run_round`, used by the TUI (in a thread worker) and by the CLI's experiment.
It never mutates the session it is given: it works on a copy, hands a fresh snapshot to the
caller's `save` after every finished stage, and returns the last one. A round whose record
already lists some stages in `stages_done` continues from the next stage, so an interrupted
round (a crash, a cancel, a closed laptop) resumes without redoing finished work.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

from engine.errors import Cancelled
from engine.loop.explanation_context import explanation_context
from engine.loop.sampling import derive_seed, training_draw
from engine.loop.trained_round import (
    learner_settings,
    stored_irl_settings,
    stored_reward_function,
)
from engine.loop.weights import demonstration_weights
from engine.session.models import RoundRecord, Session, ShapValues
from engine.session.status import round_complete

if TYPE_CHECKING:
    from engine.explanation.base import Explainer
    from engine.irl import IRLSettings, LearnedReward

PipelineStage = Literal["sample", "train", "evaluate", "attribute", "explain"]
"""A stage of the pipeline while it runs; `STAGE_RECORD` names it once it is done."""

STAGES: tuple[PipelineStage, ...] = ("sample", "train", "evaluate", "attribute", "explain")
STAGE_RECORD = {
    "sample": "sampled",
    "train": "trained",
    "evaluate": "evaluated",
    "attribute": "attributed",
    "explain": "explained",
}
"""The name each stage is recorded under in `RoundRecord.stages_done`."""

STAGE_WEIGHT = {"sample": 0.02, "train": 0.78, "evaluate": 0.08, "attribute": 0.04, "explain": 0.08}
"""Rough share of a round's time per stage, for one overall progress bar."""

Save = Callable[[Session], object]
ShouldStop = Callable[[], bool]


@dataclass(frozen=True)
class RoundProgress:
    """One progress event of a running round.

    `fraction` is the share of `stage` done (0 at its start, 1 when it finished); `loss` is
    the training loss during `train`. `overall` is the share of the whole round.
    """

    stage: PipelineStage
    fraction: float
    message: str
    loss: float | None = None

    @property
    def overall(self) -> float:
        """Share of the whole round done, weighting stages by `STAGE_WEIGHT`."""
        before = sum(STAGE_WEIGHT[s] for s in STAGES[: STAGES.index(self.stage)])
        return min(1.0, before + STAGE_WEIGHT[self.stage] * self.fraction)


class RoundCancelled(Cancelled):
    """A round was cancelled; `session` is the last snapshot saved (finished stages kept)."""

    def __init__(self, message: str, session: Session, stage: PipelineStage) -> None:
        super().__init__(message)
        self.session = session
        self.stage = stage

    def __reduce__(self) -> tuple[type, tuple[str, Session, PipelineStage]]:
        """Pickle with every argument (an exception pickles only its message by default,
        and unpickling then fails: a worker process could not report its cancellation)."""
        return type(self), (str(self.args[0]), self.session, self.stage)


@dataclass(frozen=True)
class RoundOptions:
    """How a round is computed, beyond what the session's loop settings say.

    Args:
        irl_settings: reward-learning hyperparameters (None: `IRLSettings()` defaults).
        episodes: evaluation episodes (None: the session's `loop.episodes`).
        exact_evaluation: evaluate by dynamic programming instead of sampling (episodes 0);
            used where figures must not carry sampling noise (the loop-target tests).
        attribution_method: "direct" (numpy, no numba compile) or "shap" (shap's explainer).
        keep_shap_values: store the per-row Shapley values (for plots across rounds).
        explain_hidden: also run the explainer under `shap-only` and `none` (stored, not
            shown); off by default so no data leaves the machine for text nobody reads.
        progress_interval: least seconds between two progress events of one stage.
    """

    irl_settings: IRLSettings | None = None
    episodes: int | None = None
    exact_evaluation: bool = False
    attribution_method: Literal["direct", "shap"] = "direct"
    keep_shap_values: bool = True
    explain_hidden: bool = False
    progress_interval: float = 0.1


def pending_round_index(session: Session) -> int:
    """The round `run_round` would work on: an unfinished last round, else the next one."""
    if session.rounds and not round_complete(session, session.rounds[-1]):
        return session.rounds[-1].index
    return len(session.rounds)


@dataclass
class _Reporter:
    """Passes progress events on at a bounded rate (stage starts and ends always pass)."""

    callback: Callable[[RoundProgress], None] | None
    interval: float
    _last: float = field(default=-float("inf"))

    def __call__(
        self, stage: PipelineStage, fraction: float, message: str, loss: float | None = None
    ) -> None:
        if self.callback is None:
            return
        now = time.monotonic()
        edge = fraction <= 0.0 or fraction >= 1.0
        if not edge and now - self._last < self.interval:
            return
        self._last = now
        self.callback(RoundProgress(stage, min(max(fraction, 0.0), 1.0), message, loss))


@dataclass
class _Run:
    """The state of one `run_round` call: the working copy, its record, the learned reward."""

    work: Session
    record: RoundRecord
    options: RoundOptions
    save: Save
    report: _Reporter
    should_stop: ShouldStop | None
    explainer: Explainer | None
    learned: LearnedReward | None = None
    snapshot: Session | None = None

    def stopped(self) -> bool:
        return self.should_stop is not None and bool(self.should_stop())

    def finish(self, stage: PipelineStage, seconds: float) -> None:
        """Record `stage` as done with its time, and save a snapshot."""
        pipeline = dict(self.record.hyperparameters.get("pipeline", {}))
        timings = dict(pipeline.get("stage_seconds", {}))
        timings[stage] = round(seconds, 4)
        pipeline["stage_seconds"] = timings
        self.record.hyperparameters = {**self.record.hyperparameters, "pipeline": pipeline}
        self.record.stages_done = [*self.record.stages_done, STAGE_RECORD[stage]]
        self.snapshot = self.work.model_copy(deep=True)
        self.save(self.snapshot)

    def note(self, **values: Any) -> None:
        """Add `values` to the record's `hyperparameters["pipeline"]`."""
        pipeline = {**self.record.hyperparameters.get("pipeline", {}), **values}
        self.record.hyperparameters = {**self.record.hyperparameters, "pipeline": pipeline}


def run_round(
    session: Session,
    *,
    save: Save,
    options: RoundOptions | None = None,
    explainer: Explainer | None = None,
    progress: Callable[[RoundProgress], None] | None = None,
    should_stop: ShouldStop | None = None,
) -> Session:
    """Run (or resume) the pending round of `session` and return the updated session.

    `save(snapshot)` is called after every finished stage with a snapshot the pipeline never
    touches again (safe to keep from another thread). `explainer` defaults to the offline
    one. `progress` receives `RoundProgress` events at most every `options.progress_interval`
    seconds per stage. When `should_stop()` turns true the round stops at the next check and
    `RoundCancelled` (an `engine.errors.Cancelled`) is raised, carrying the last snapshot:
    every stage finished before it stays saved. No global state: safe in a thread worker.

    Raises ValueError when the round's demonstrations are not all given, or when a round
    after round 0 follows one whose choice is not `correct`.
    """
    options = options or RoundOptions()
    work = session.model_copy(deep=True)
    index = pending_round_index(work)
    if index > 0 and work.rounds[index - 1].choice != "correct":
        raise ValueError(
            f"round {index} needs round {index - 1}'s choice to be 'correct' (it is "
            f"{work.rounds[index - 1].choice!r})"
        )
    if index == len(work.rounds):
        work.rounds = [*work.rounds, RoundRecord(index=index)]
    record = work.rounds[index]
    if "sampled" not in record.stages_done:  # a fresh (or never-drawn) record: draw now
        draw = training_draw(work, index)  # raises if demonstrations are missing
        record.training_set = list(draw.training_set)
        record.sampled_ids = list(draw.sampled_ids)
        record.sample_seed = draw.sample_seed
        record.seed = derive_seed(work.loop.seed, index, "train")
        loop = work.loop
        record.training_weights = demonstration_weights(
            [work.demonstration(i) for i in record.training_set],
            round_index=index,
            learner=loop.learner,
            failure_weight=loop.failure_weight,
            recency_weight=loop.recency_weight,
        )
    run = _Run(
        work=work,
        record=record,
        options=options,
        save=save,
        report=_Reporter(progress, options.progress_interval),
        should_stop=should_stop,
        explainer=explainer,
        snapshot=session,
    )
    steps: dict[PipelineStage, Callable[[_Run], None]] = {
        "sample": _sample,
        "train": _train,
        "evaluate": _evaluate,
        "attribute": _attribute,
        "explain": _explain,
    }
    for stage in STAGES:
        if STAGE_RECORD[stage] in run.record.stages_done:
            continue
        if stage == "explain" and not (work.condition == "explained" or options.explain_hidden):
            continue
        if run.stopped():
            raise RoundCancelled(f"round {index} was cancelled", run.snapshot, stage)
        started = time.perf_counter()
        try:
            steps[stage](run)
        except RoundCancelled:
            raise
        except Cancelled as error:
            raise RoundCancelled(str(error), run.snapshot, stage) from error
        run.finish(stage, time.perf_counter() - started)
    if run.snapshot is session:  # nothing was left to do
        return work
    return run.snapshot


def _sample(run: _Run) -> None:
    """The draw was made when the record was created; this stage makes it saved."""
    run.report("sample", 0.0, "Choosing the demonstrations to learn from")
    run.report("sample", 1.0, f"Training on {len(run.record.training_set)} demonstrations")


def _learn(run: _Run, message: str) -> LearnedReward:
    """Learn the round's reward (deterministic for the record's seed)."""
    from engine.irl import learn_reward

    settings = run.options.irl_settings or learner_settings(run.work.loop.learner)
    if "reward_bound" in run.record.hyperparameters:  # relearning: what it was trained with
        settings = stored_irl_settings(run.record.hyperparameters)
    demos = [run.work.demonstration(i) for i in run.record.training_set]
    stored = run.record.training_weights
    weights = [float(stored.get(i, 1.0)) for i in run.record.training_set]
    cap = max(settings.max_iterations, 1)

    def on_progress(iteration: int, loss: float) -> None:
        run.report("train", iteration / cap, f"{message} (step {iteration}, loss {loss:.3f})", loss)

    run.report("train", 0.0, message)
    return learn_reward(
        run.work.world.to_config(),
        demos,
        seed=run.record.seed,
        settings=settings,
        weights=weights,
        progress=on_progress,
        should_stop=run.should_stop,
    )


def _train(run: _Run) -> None:
    """Learn the reward and its policy; store settings, curve, reward, policy and time."""
    learned = _learn(run, "Learning what your demonstrations reward")
    run.learned = learned
    record = run.record
    record.hyperparameters = {
        **learned.settings.to_dict(),
        "pipeline": {
            **record.hyperparameters.get("pipeline", {}),
            "train_seed": record.seed,
            "iterations": learned.iterations,
            "horizon": learned.horizon,
        },
    }
    record.reward_network = learned.network_state
    record.loss_curve = [float(x) for x in learned.loss_curve]
    record.state_reward = [float(x) for x in learned.state_reward]
    record.policy = learned.policy.astype(int).tolist()
    record.training_seconds = float(learned.seconds)
    run.report("train", 1.0, f"Learned the reward in {learned.iterations} steps")


def _evaluate(run: _Run) -> None:
    """Test the policy on the true reward (sampled, seeded; or exactly)."""
    import numpy as np

    from engine.evaluation import evaluate_policy
    from engine.planning import exact_evaluation

    config = run.work.world.to_config()
    policy = np.asarray(run.record.policy, dtype=np.int64)
    if run.options.exact_evaluation:
        run.report("evaluate", 0.0, "Computing the agent's results exactly")
        result = exact_evaluation(config, policy)
        run.note(evaluation_method="exact")
    else:
        episodes = run.options.episodes or run.work.loop.episodes
        seed = derive_seed(run.work.loop.seed, run.record.index, "evaluate")
        run.report("evaluate", 0.0, f"Testing the agent in {episodes} games")
        result = evaluate_policy(config, policy, episodes=episodes, seed=seed)
        run.note(evaluation_method="sampled", evaluation_seed=seed, evaluation_episodes=episodes)
    run.record.evaluation = result
    run.report("evaluate", 1.0, f"The agent won {result.win_rate:.0%} of its games")


def _attribute(run: _Run) -> None:
    """Shapley values of the learned reward at the visited states, weighted by visits."""
    from engine.attribution import attribute_reward, visited_states
    from engine.features import feature_matrix
    from engine.model import TabularModel

    reward_function = run.learned.reward_function if run.learned is not None else None
    if reward_function is None:  # resumed after training: the saved network, else relearn
        reward_function = stored_reward_function(run.record)
    if reward_function is None:
        run.learned = _learn(run, "Re-learning the reward to explain it")
        reward_function = run.learned.reward_function
    run.report("attribute", 0.0, "Working out what the agent pays attention to")
    model = TabularModel.from_config(run.work.world.to_config())
    background = feature_matrix(model)
    demos = [run.work.demonstration(i) for i in run.record.training_set]
    state_ids, counts = visited_states(demos, model.state_index)
    attribution = attribute_reward(
        reward_function,
        background,
        background[state_ids],
        counts,
        method=run.options.attribution_method,
        row_states=state_ids,
    )
    run.note(attribution_method=run.options.attribution_method)
    run.record.shap = list(attribution.summary)
    if run.options.keep_shap_values:
        run.record.shap_values = ShapValues(
            state_ids=[int(s) for s in state_ids],
            cells=[(int(model.state_agent[s]), int(model.state_monster[s])) for s in state_ids],
            weights=[float(w) for w in counts],
            values=attribution.values.tolist(),
            base_value=float(attribution.base_value),
        )
    run.report("attribute", 1.0, "Computed the Shapley values")


def _explain(run: _Run) -> None:
    """Ask the explainer for the round's explanation (the offline one by default)."""
    from engine.explanation import OfflineExplainer

    explainer = run.explainer or OfflineExplainer()
    context = explanation_context(run.work, run.record.index)
    run.report("explain", 0.0, f"Writing the explanation ({explainer.backend}, {explainer.model})")
    run.record.explanation = explainer.explain(context, should_stop=run.should_stop)
    run.report("explain", 1.0, "The explanation is ready")
