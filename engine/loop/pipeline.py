"""The round pipeline (DESIGN §1, §9): sample → train → evaluate → attribute → explain.

`round_stages` yields a new session after every finished stage; its caller is the one
writer that saves it (the App on its own thread, the CLI in its loop). Sessions are frozen,
so nothing is copied to keep a snapshot safe: each stage makes a new record and a new
session, and the one given is never changed. A round whose record already lists some stages
in `stages_done` continues from the next stage, so an interrupted round (a crash, a cancel, a
closed laptop) resumes without redoing finished work. `run_round` drives it for callers that
want the final session (and a `save` per stage).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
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
from engine.session.models import (
    PipelineNotes,
    RoundRecord,
    Session,
    ShapValues,
    TrainingSettings,
)
from engine.session.replaced import replaced
from engine.session.status import round_complete
from engine.stages import PIPELINE_STAGES, ProgressListener, ProgressThrottle, Stage

if TYPE_CHECKING:
    from engine.explanation.base import Explainer
    from engine.irl import LearnedReward
    from engine.irl.settings import IRLSettings

Save = Callable[[Session], object]
ShouldStop = Callable[[], bool]
Changes = dict[str, Any]
"""Fields of the round's record a stage sets."""


class RoundCancelled(Cancelled):
    """A round was cancelled; `session` is the last one yielded (finished stages kept)."""

    def __init__(self, message: str, session: Session, stage: Stage) -> None:
        super().__init__(message)
        self.session = session
        self.stage = stage

    def __reduce__(self) -> tuple[type, tuple[str, Session, Stage]]:
        """Pickle with every argument (an exception pickles only its message by default,
        and unpickling then fails: a worker process could not report its cancellation)."""
        return type(self), (str(self.args[0]), self.session, self.stage)


@dataclass(frozen=True)
class RoundOptions:
    """How a round is computed, beyond what the session's loop settings say.

    Args:
        irl_settings: reward-learning hyperparameters (None: the session's learner's).
        episodes: evaluation episodes (None: the session's `loop.episodes`).
        exact_evaluation: evaluate by dynamic programming instead of sampling (episodes 0);
            used where figures must not carry sampling noise (the loop-target tests).
        attribution_method: "direct" (numpy, no numba compile) or "shap" (shap's explainer).
        keep_shap_values: store the per-row Shapley values (for plots across rounds).
        explain_hidden: also run the explainer under `shap-only` and `none` (stored, not
            shown); off by default so no data leaves the machine for text nobody reads.
        progress_interval: least seconds between two progress events of one stage (the one
            throttle of a round's progress: listeners show what they receive).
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
class _Run:
    """One round being computed: the session so far, its record, the learned reward."""

    session: Session
    record: RoundRecord
    options: RoundOptions
    report: ProgressThrottle
    should_stop: ShouldStop | None
    explainer: Explainer | None
    learned: LearnedReward | None = None

    def stopped(self) -> bool:
        return self.should_stop is not None and bool(self.should_stop())

    def pipeline_notes(self, **values: Any) -> Changes:
        """The record's `pipeline` notes with `values` added."""
        return {"pipeline": replaced(self.record.pipeline, **values)}

    def finish(self, stage: Stage, changes: Changes, seconds: float) -> Session:
        """A new record with the stage's `changes`, its time and its name; the new session.

        One validation of the record per stage (a 16x16 policy is 65,536 numbers)."""
        notes: PipelineNotes = changes.get("pipeline", self.record.pipeline)
        times = {**notes.stage_seconds, stage: round(seconds, 4)}
        fields = {
            **changes,
            "pipeline": replaced(notes, stage_seconds=times),
            "stages_done": [*self.record.stages_done, stage],
        }
        self.record = replaced(self.record, **fields)
        self.session = self.session.with_round(self.record)
        return self.session


def _new_record(session: Session, index: int) -> RoundRecord:
    """The record of a round about to start: its training draw, seeds and weights."""
    draw = training_draw(session, index)  # raises if demonstrations are missing
    training_set = list(draw.training_set)
    loop = session.loop
    return RoundRecord(
        index=index,
        training_set=training_set,
        sampled_ids=list(draw.sampled_ids),
        sample_seed=draw.sample_seed,
        seed=derive_seed(loop.seed, index, "train"),
        training_weights=demonstration_weights(
            [session.demonstration(i) for i in training_set],
            round_index=index,
            learner=loop.learner,
            failure_weight=loop.failure_weight,
            recency_weight=loop.recency_weight,
        ),
    )


def round_stages(
    session: Session,
    *,
    options: RoundOptions | None = None,
    explainer: Explainer | None = None,
    progress: ProgressListener | None = None,
    should_stop: ShouldStop | None = None,
) -> Iterator[Session]:
    """Run (or resume) the pending round of `session`, yielding a new session per stage.

    Each session yielded holds every stage finished so far and is the one to save; the
    round's result is the last. `explainer` defaults to the offline one. `progress`
    receives `RoundProgress` events at most every `options.progress_interval` seconds per
    stage. When `should_stop()` turns true the round stops at the next check and
    `RoundCancelled` (an `engine.errors.Cancelled`) is raised, carrying the last session
    yielded: every stage finished before it stays saved. No global state: safe in a thread.

    Raises ValueError when the round's demonstrations are not all given, or when a round
    after round 0 follows one whose choice is not `correct`.
    """
    options = options or RoundOptions()
    index = pending_round_index(session)
    if index > 0 and session.rounds[index - 1].choice != "correct":
        raise ValueError(
            f"round {index} needs round {index - 1}'s choice to be 'correct' (it is "
            f"{session.rounds[index - 1].choice!r})"
        )
    if index < len(session.rounds) and Stage.SAMPLE in session.rounds[index].stages_done:
        record = session.rounds[index]
    else:  # a fresh (or never-drawn) record: draw now
        record = _new_record(session, index)
    run = _Run(
        session=session,
        record=record,
        options=options,
        report=ProgressThrottle(progress, options.progress_interval),
        should_stop=should_stop,
        explainer=explainer,
    )
    last = session
    for stage in PIPELINE_STAGES:
        if stage in run.record.stages_done:
            continue
        if stage == Stage.EXPLAIN and not (
            session.condition == "explained" or options.explain_hidden
        ):
            continue
        if run.stopped():
            raise RoundCancelled(f"round {index} was cancelled", last, stage)
        started = time.perf_counter()
        try:
            changes = _STEPS[stage](run)
        except RoundCancelled:
            raise
        except Cancelled as error:
            raise RoundCancelled(str(error), last, stage) from error
        last = run.finish(stage, changes, time.perf_counter() - started)
        yield last


def run_round(
    session: Session,
    *,
    save: Save | None = None,
    options: RoundOptions | None = None,
    explainer: Explainer | None = None,
    progress: ProgressListener | None = None,
    should_stop: ShouldStop | None = None,
) -> Session:
    """Run (or resume) the pending round of `session` and return the final session.

    `round_stages` with `save(session)` called after every finished stage (the caller's
    writer: a `LockedSaver`, `OpenSession.save`). Returns `session` itself when nothing was
    left to do. Raises what `round_stages` raises.
    """
    last = session
    for last in round_stages(
        session,
        options=options,
        explainer=explainer,
        progress=progress,
        should_stop=should_stop,
    ):
        if save is not None:
            save(last)
    return last


def _sample(run: _Run) -> Changes:
    """The draw was made when the record was created; this stage makes it saved."""
    run.report(Stage.SAMPLE, 0.0, "Choosing the demonstrations to learn from")
    run.report(Stage.SAMPLE, 1.0, f"Training on {len(run.record.training_set)} demonstrations")
    return {}


def _learn(run: _Run, message: str) -> LearnedReward:
    """Learn the round's reward (deterministic for the record's seed)."""
    from engine.irl import learn_reward

    settings = stored_irl_settings(run.record)  # relearning: what it was trained with
    if settings is None:
        settings = run.options.irl_settings or learner_settings(run.session.loop.learner)
    demos = [run.session.demonstration(i) for i in run.record.training_set]
    stored = run.record.training_weights
    weights = [float(stored.get(i, 1.0)) for i in run.record.training_set]
    cap = max(settings.max_iterations, 1)

    def on_progress(iteration: int, loss: float) -> None:
        step = f"{message} (step {iteration}, loss {loss:.3f})"
        run.report(Stage.TRAIN, iteration / cap, step, loss)

    run.report(Stage.TRAIN, 0.0, message)
    learned = learn_reward(
        run.session.world.to_config(),
        demos,
        seed=run.record.seed,
        # Every iteration is reported: the round's one throttle is `run.report`'s.
        settings=dataclasses.replace(settings, progress_interval=0.0),
        weights=weights,
        progress=on_progress,
        should_stop=run.should_stop,
    )
    return dataclasses.replace(learned, settings=settings)  # what it keeps: the settings given


def _train(run: _Run) -> Changes:
    """Learn the reward and its policy; keep settings, curve, reward, policy and time."""
    learned = _learn(run, "Learning what your demonstrations reward")
    run.learned = learned
    notes = run.pipeline_notes(
        train_seed=run.record.seed, iterations=learned.iterations, horizon=learned.horizon
    )
    run.report(Stage.TRAIN, 1.0, f"Learned the reward in {learned.iterations} steps")
    return {
        **notes,
        "hyperparameters": TrainingSettings.of(learned.settings),
        "reward_network": learned.network_state,
        "loss_curve": [float(x) for x in learned.loss_curve],
        "state_reward": [float(x) for x in learned.state_reward],
        "policy": learned.policy.astype(int).tolist(),
        "training_seconds": float(learned.seconds),
    }


def _evaluate(run: _Run) -> Changes:
    """Test the policy on the true reward (sampled, seeded; or exactly)."""
    import numpy as np

    from engine.evaluation import evaluate_policy
    from engine.planning import exact_evaluation

    config = run.session.world.to_config()
    policy = np.asarray(run.record.policy, dtype=np.int64)
    if run.options.exact_evaluation:
        run.report(Stage.EVALUATE, 0.0, "Computing the agent's results exactly")
        result = exact_evaluation(config, policy)
        notes = run.pipeline_notes(evaluation_method="exact")
    else:
        episodes = run.options.episodes or run.session.loop.episodes
        seed = derive_seed(run.session.loop.seed, run.record.index, "evaluate")
        testing = f"Testing the agent in {episodes:,} games"
        run.report(Stage.EVALUATE, 0.0, testing)
        result = evaluate_policy(
            config,
            policy,
            episodes=episodes,
            seed=seed,
            should_stop=run.stopped,
            progress=lambda fraction: run.report(Stage.EVALUATE, fraction, testing),
        )
        notes = run.pipeline_notes(
            evaluation_method="sampled", evaluation_seed=seed, evaluation_episodes=episodes
        )
    run.report(Stage.EVALUATE, 1.0, f"The agent won {result.win_rate:.0%} of its games")
    return {**notes, "evaluation": result}


def _attribute(run: _Run) -> Changes:
    """Shapley values of the learned reward at the visited states, weighted by visits."""
    from engine.attribution import attribute_reward, visited_states
    from engine.features import feature_matrix
    from engine.model import TabularModel

    network = run.learned.network if run.learned is not None else None
    if network is None:  # resumed after training: the saved network, else relearn
        network = stored_reward_function(run.record)
    if network is None:
        run.learned = _learn(run, "Re-learning the reward to explain it")
        network = run.learned.network
    run.report(Stage.ATTRIBUTE, 0.0, "Working out what the agent pays attention to")
    model = TabularModel.from_config(run.session.world.to_config())
    background = feature_matrix(model)
    demos = [run.session.demonstration(i) for i in run.record.training_set]
    state_ids, counts = visited_states(demos, model.state_index)
    attribution = attribute_reward(
        network,
        background,
        background[state_ids],
        counts,
        method=run.options.attribution_method,
        row_states=state_ids,
        pair_rewards=network.pair_rewards,  # the first layer once per part of a row
    )
    changes: Changes = {
        **run.pipeline_notes(attribution_method=run.options.attribution_method),
        "shap": list(attribution.summary),
    }
    if run.options.keep_shap_values:
        changes["shap_values"] = ShapValues(
            state_ids=[int(s) for s in state_ids],
            cells=[(int(model.state_agent[s]), int(model.state_monster[s])) for s in state_ids],
            weights=[float(w) for w in counts],
            values=attribution.values.tolist(),
            base_value=float(attribution.base_value),
        )
    run.report(Stage.ATTRIBUTE, 1.0, "Computed the Shapley values")
    return changes


def _explain(run: _Run) -> Changes:
    """Ask the explainer for the round's explanation (the offline one by default)."""
    from engine.explanation import OfflineExplainer

    explainer = run.explainer or OfflineExplainer()
    context = explanation_context(run.session, run.record.index)
    where = f"{explainer.backend}, {explainer.model}"
    run.report(Stage.EXPLAIN, 0.0, f"Writing the explanation ({where})")
    explanation = explainer.explain(context, should_stop=run.should_stop)
    run.report(Stage.EXPLAIN, 1.0, "The explanation is ready")
    return {"explanation": explanation}


_STEPS: dict[Stage, Callable[[_Run], Changes]] = {
    Stage.SAMPLE: _sample,
    Stage.TRAIN: _train,
    Stage.EVALUATE: _evaluate,
    Stage.ATTRIBUTE: _attribute,
    Stage.EXPLAIN: _explain,
}
"""What each pipeline stage computes: the record fields it sets."""
