"""The headless experiment (DESIGN §11, §13): the corrective loop with simulated demonstrators.

For every slip level and seed, one simulated session: 15 naive demonstrations, round 0, then
`rounds` corrective rounds of 5 new demonstrations (by the corrective demonstrator, reading the
round's feedback under the study condition) plus 10 drawn from the earlier ones. Under
`explained`, a person told that the agent is at its best finishes (`finishes`). It returns one
row per round, in the shape of the paper's Table 1, and optionally writes every session file.
Sessions run in parallel processes (`engine.loop.parallel`).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, get_args

from engine.errors import SettingError
from engine.explanation.types import Backend
from engine.loop.cluster import CLUSTERS, Cluster, JobFailed
from engine.loop.corrective import CorrectiveDemonstrator
from engine.loop.pipeline import RoundOptions, run_round
from engine.loop.sampling import derive_seed
from engine.loop.weights import FAILURE_WEIGHT, RECENCY_WEIGHT
from engine.session.models import (
    MAX_EPISODES,
    MAX_SEED,
    Condition,
    Learner,
    LoopSettings,
    Sampling,
    Session,
    WorldSettings,
)
from engine.stages import RoundProgress

if TYPE_CHECKING:
    from engine.explanation.base import Explainer
    from engine.irl import IRLSettings

ROW_KEYS = (
    "slip",
    "round",
    "seed",
    "mean_return",
    "win_rate",
    "eaten_rate",
    "hole_rate",
    "timeout_rate",
    "episodes",
    "train_seconds",
    "condition",
    "learner",
    "sampling",
    "explainer",
    "fallbacks",
)
"""The keys of every experiment row (`experiment --json`), in this order. `explainer` is the
backend that was asked (None where the condition shows no explanation); `fallbacks` counts
the round's explanations that came from the offline fallback instead (0 or 1)."""


MAX_EXTRA = 100
"""Most extra naive games played for a first round that has no won game yet."""


@dataclass(frozen=True)
class ExperimentSettings:
    """What to run: slip levels x seeds, corrective rounds, condition, explainer, evaluation.

    `rounds` counts corrective rounds after round 0. `explainer` is a backend name; an LLM
    backend reads its settings from the environment in whichever process runs the session
    (API keys are never pickled) and runs serially. `exact_evaluation` evaluates by dynamic
    programming (episodes 0) instead of sampling `episodes` games. `sessions_dir` writes one
    session file per simulated session. `workers` > 1 runs sessions in that many processes;
    `cluster` "ray" runs them as Ray tasks instead (`ray_address` joins a running cluster;
    None: `RAY_ADDRESS` or a local Ray of `workers` CPUs), with the same results.
    `sampling` is how a corrective round draws its earlier demonstrations: "uniform" (the
    paper) or "recency" (its future work: later rounds weigh more). `learner`,
    `failure_weight` and `recency_weight` choose the reward learner of DESIGN §5.
    """

    slips: tuple[float, ...] = (0.0, 0.1, 0.2)
    rounds: int = 2
    seeds: tuple[int, ...] = (0,)
    episodes: int = 1000
    condition: Condition = "explained"
    explainer: Backend = "offline"
    exact_evaluation: bool = False
    irl_settings: IRLSettings | None = None
    attribution_method: str = "direct"
    sessions_dir: Path | None = None
    workers: int = 2
    initial_demonstrations: int = 15
    corrective_demonstrations: int = 5
    sampled_demonstrations: int = 10
    sampling: Sampling = "uniform"
    learner: Learner = "people"
    failure_weight: float = FAILURE_WEIGHT
    recency_weight: float = RECENCY_WEIGHT
    cluster: Cluster = "local"
    ray_address: str | None = None

    def __post_init__(self) -> None:
        """Reject settings that would run nothing or fail midway (why: runs are long).

        Raises `SettingError` (a ValueError) naming the field; the CLI names its flag instead.
        """
        if not self.slips:
            raise SettingError("slips", "needs at least one slip level")
        if any(not 0.0 <= s <= 1.0 for s in self.slips):
            raise SettingError("slips", f"must be between 0 and 1, got {list(self.slips)}")
        if not self.seeds:
            raise SettingError("seeds", "needs at least one seed")
        if any(not 0 <= seed <= MAX_SEED for seed in self.seeds):  # what a session file holds
            raise SettingError(
                "seeds",
                f"must be whole numbers 0 or more (at most {MAX_SEED}), got {list(self.seeds)}",
            )
        for name in ("rounds", "sampled_demonstrations"):
            _check_count(self, name, 0)
        for name in ("episodes", "workers", "initial_demonstrations", "corrective_demonstrations"):
            _check_count(self, name, 1)
        if self.episodes > MAX_EPISODES:
            raise SettingError("episodes", f"must be {MAX_EPISODES} or fewer, got {self.episodes}")
        for name, allowed in (
            ("condition", get_args(Condition)),
            ("explainer", get_args(Backend)),
            ("learner", get_args(Learner)),
            ("sampling", get_args(Sampling)),
            ("cluster", CLUSTERS),
        ):
            value = getattr(self, name)
            if value not in allowed:
                words = ", ".join(repr(a) for a in allowed)
                raise SettingError(name, f"must be one of {words}, got {value!r}")
        for name in ("failure_weight", "recency_weight"):
            value = getattr(self, name)
            if not 0.0 <= value <= 1000.0:
                raise SettingError(name, f"must be a number from 0 to 1000, got {value!r}")


def _check_count(settings: ExperimentSettings, name: str, least: int) -> None:
    """Raise `SettingError` unless the field `name` is a whole number of at least `least`."""
    value = getattr(settings, name)
    if isinstance(value, bool) or not isinstance(value, int):
        raise SettingError(name, f"must be a whole number, got {value!r}")
    if value < least:
        raise SettingError(name, f"must be {least} or more, got {value}")


@dataclass(frozen=True)
class ExperimentProgress:
    """A progress event: which simulated session, which round, and the round's own event."""

    slip: float
    seed: int
    round: int
    rounds: int
    event: RoundProgress | None
    finished: bool = False

    def worth_sending(self) -> bool:
        """Whether a worker process sends this event on: a round's end always, a stage's
        only at its start and end (why: the queue is a pipe; thousands of events slow it)."""
        return self.finished or self.event is None or self.event.fraction in (0.0, 1.0)


@dataclass(frozen=True)
class ExperimentResult:
    """The rows (see `ROW_KEYS`), the simulated sessions, and the total wall time."""

    rows: tuple[dict[str, Any], ...]
    sessions: tuple[Session, ...]
    seconds: float


ProgressCallback = Callable[[ExperimentProgress], None]


def _explainer(backend: Backend) -> Explainer:
    """The explainer of `backend`, its settings read from this process's environment.

    The experiment's own choice wins over WUMPUS_TUI_EXPLAINER (even a malformed one).
    """
    from engine.explanation import make_explainer, resolve_explainer_settings

    return make_explainer(resolve_explainer_settings(backend, os.environ))


def round_row(slip: float, seed: int, session: Session, index: int) -> dict[str, Any]:
    """The experiment row of round `index` of a simulated session (keys: `ROW_KEYS`)."""
    record = session.rounds[index]
    ev = record.evaluation
    if ev is None:
        raise ValueError(f"round {index} of session {session.id} has no evaluation")
    explanation = record.explanation
    return {
        "slip": slip,
        "round": index,
        "seed": seed,
        "mean_return": ev.mean_return,
        "win_rate": ev.win_rate,
        "eaten_rate": ev.eaten_rate,
        "hole_rate": ev.hole_rate,
        "timeout_rate": ev.timeout_rate,
        "episodes": ev.episodes,
        "train_seconds": record.training_seconds,
        "condition": session.condition,
        "learner": session.loop.learner,
        "sampling": session.loop.sampling,
        "explainer": session.explainer if session.condition == "explained" else None,
        "fallbacks": int(explanation is not None and explanation.fallback_from is not None),
    }


def finishes(session: Session, index: int) -> bool:
    """Whether the simulated person finishes after round `index`: under `explained` the
    explanation of an agent at its best says so first and suggests finishing (DESIGN §8), and
    the person does; the later rows then report the agent they finished with (no more games,
    `train_seconds` 0). Under `shap-only` and `none` nothing suggests it, and they play on."""
    from engine.loop.explanation_context import round_standing

    if session.condition != "explained":
        return False
    standing = round_standing(session, index)
    return standing is not None and standing.at_best


def new_simulated_session(settings: ExperimentSettings, slip: float, seed: int) -> Session:
    """An empty session for one simulated run, with a fresh id and the experiment's settings."""
    from engine.session.ids import make_session_id

    name = f"experiment {settings.condition} slip {slip:g} seed {seed}"
    return Session(
        id=make_session_id(name),
        name=name,
        condition=settings.condition,
        explainer=settings.explainer,
        world=WorldSettings(slip=slip),
        loop=LoopSettings(
            initial_demonstrations=settings.initial_demonstrations,
            corrective_demonstrations=settings.corrective_demonstrations,
            sampled_demonstrations=settings.sampled_demonstrations,
            sampling=settings.sampling,
            episodes=settings.episodes,
            seed=seed,
            learner=settings.learner,
            failure_weight=settings.failure_weight,
            recency_weight=settings.recency_weight,
        ),
    )


def simulate_session(
    settings: ExperimentSettings,
    slip: float,
    seed: int,
    progress: ProgressCallback | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> tuple[list[dict[str, Any]], Session]:
    """Run one simulated session (naive start, corrective rounds) and return its rows and file.

    Deterministic for (settings, slip, seed) apart from timings and the session id. When
    `should_stop()` turns true the running round stops at its next check (`Cancelled`).
    """
    from engine.simulation import simulate_demonstrations

    session = new_simulated_session(settings, slip, seed)
    config = session.world.to_config()
    save: Callable[[Session], object] = lambda _snapshot: None  # noqa: E731
    if settings.sessions_dir is not None:
        from engine.session import SessionStore
        from engine.session.locked_save import LockedSaver

        save = LockedSaver(SessionStore(settings.sessions_dir))  # issue 12: under the lock
    options = RoundOptions(
        irl_settings=settings.irl_settings,
        exact_evaluation=settings.exact_evaluation,
        attribution_method=settings.attribution_method,  # type: ignore[arg-type]
    )
    explainer = _explainer(settings.explainer) if settings.condition == "explained" else None
    first = simulate_demonstrations(
        config,
        "naive",
        settings.initial_demonstrations,
        derive_seed(seed, 0, "demonstrate"),
    )
    # A round never trains on failures alone (DESIGN §9): like a person asked for one more
    # game, the naive demonstrator plays on until one of its games reached the goal.
    extra = 0
    while not any(d.outcome == "goal" for d in first) and extra < MAX_EXTRA:
        extra += 1
        first += simulate_demonstrations(
            config,
            "naive",
            1,
            derive_seed(seed + extra, 0, "demonstrate"),
            first_index=len(first),
        )
    session = session.changed(demonstrations=first)
    demonstrator = CorrectiveDemonstrator()
    rows: list[dict[str, Any]] = []
    finished_at: int | None = None
    for index in range(settings.rounds + 1):
        if finished_at is not None:
            # The person finished with the agent at its best: later rounds report that agent.
            carried = round_row(slip, seed, session, finished_at)
            rows.append({**carried, "round": index, "train_seconds": 0.0})
            if progress is not None:
                progress(
                    ExperimentProgress(slip, seed, index, settings.rounds, None, finished=True)
                )
            continue
        if index > 0:
            session = session.with_round_changes(index - 1, choice="correct")
            previous = session.rounds[index - 1]
            demonstrator = demonstrator.after_round(settings.condition, previous)
            new = demonstrator.demonstrate(
                config,
                settings.corrective_demonstrations,
                derive_seed(seed, index, "demonstrate"),
                round_index=index,
                first_index=len(session.demonstrations),
            )
            session = session.changed(demonstrations=[*session.demonstrations, *new])

        def on_round(event: RoundProgress, index: int = index) -> None:
            if progress is not None:
                progress(ExperimentProgress(slip, seed, index, settings.rounds, event))

        session = run_round(
            session,
            save=save,
            options=options,
            explainer=explainer,
            progress=on_round,
            should_stop=should_stop,
        )
        rows.append(round_row(slip, seed, session, index))
        if progress is not None:
            progress(ExperimentProgress(slip, seed, index, settings.rounds, None, finished=True))
        if finishes(session, index):
            finished_at = index
    session = session.with_round_changes(len(session.rounds) - 1, choice="finish")
    save(session)
    return rows, session


def run_experiment(
    settings: ExperimentSettings, progress: ProgressCallback | None = None
) -> ExperimentResult:
    """Run every (slip, seed) simulated session and return rows sorted by slip, seed, round."""
    started = time.perf_counter()
    jobs = [(slip, seed) for slip in settings.slips for seed in settings.seeds]
    workers = min(settings.workers, len(jobs))
    if settings.explainer != "offline":
        workers = 1  # network-bound, rate-limited, and keys stay in this process
    results: dict[tuple[float, int], tuple[list, Session]] = {}
    if workers <= 1 and settings.cluster == "local":
        for slip, seed in jobs:
            results[(slip, seed)] = simulate_session(settings, slip, seed, progress)
    else:
        results = dict(zip(jobs, _run_jobs(settings, jobs, max(workers, 1), progress), strict=True))
    rows = sorted(
        (row for rows_, _ in results.values() for row in rows_),
        key=lambda r: (r["slip"], r["seed"], r["round"]),
    )
    sessions = tuple(results[job][1] for job in jobs)
    return ExperimentResult(tuple(rows), sessions, time.perf_counter() - started)


def _run_jobs(
    settings: ExperimentSettings,
    jobs: list[tuple[float, int]],
    workers: int,
    progress: ProgressCallback | None,
) -> list[tuple[list[dict[str, Any]], Session]]:
    """The sessions of `jobs` on the chosen executor (`engine.loop.cluster`).

    Under the pool every worker writes its session as it goes; on Ray a task may run on
    another machine, so tasks write nothing and the driver saves each session as it arrives.
    """
    from engine.loop.cluster import run_jobs
    from engine.loop.parallel import warm_up

    on_ray = settings.cluster == "ray"
    task_settings = replace(settings, sessions_dir=None) if on_ray else settings
    on_result = None
    if on_ray and settings.sessions_dir is not None:
        from engine.session import SessionStore
        from engine.session.locked_save import LockedSaver

        saver = LockedSaver(SessionStore(settings.sessions_dir))

        def on_result(_index: int, result: tuple[list[dict[str, Any]], Session]) -> None:
            saver(result[1])
            saver.close()

    try:
        return run_jobs(
            simulate_session,
            [(task_settings, slip, seed) for slip, seed in jobs],
            workers,
            progress,
            cluster=settings.cluster,
            address=settings.ray_address,
            forward=ExperimentProgress.worth_sending,
            warm_up=lambda: warm_up(settings.slips[0], settings.irl_settings),
            on_result=on_result,
        )
    except JobFailed as failed:
        slip, seed = jobs[failed.index]
        raise JobFailed(
            failed.index, f"the session at slip {slip:g}, seed {seed} failed: {failed.reason}"
        ) from None
