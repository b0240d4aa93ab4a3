"""`study simulate` (DESIGN §15): a pilot of the study with simulated participants.

Each simulated participant goes through the study's own code path, as a person at the door
would: added with a code (balanced assignment), the code typed (as people type it: lower
case, spaces), consent agreed, their own session opened by `open_participant_session`, then
the session's status leads as it leads the app: games (saved one by one), the round pipeline
(`engine.loop.run_round`, saved per stage), results seen, a rating and a choice, corrective
games, and at the study's last round the closing questions. Participants run in parallel
processes (`engine.loop.parallel`); each job opens the study itself and writes only its own
participant's session.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from engine.demonstrations import now_iso
from engine.loop.cluster import Cluster
from engine.loop.pipeline import RoundOptions, run_round
from engine.session.models import Interview, Session
from engine.session.status import session_status
from engine.stages import Stage
from engine.study.errors import StudyError
from engine.study.participants import NewParticipant, Participant
from engine.study.people import MAX_EXTRA_GAMES, PeopleKind, SimulatedParticipant, temperament
from engine.study.rules import rounds_left
from engine.study.settings import StudySettings
from engine.study.status import session_done
from engine.study.study import Study

if TYPE_CHECKING:
    from engine.explanation.base import Explainer


@dataclass(frozen=True)
class SimulationProgress:
    """A simulated participant finished a round (`finished`: their whole session)."""

    participant: str
    round: int
    rounds: int
    finished: bool = False


@dataclass(frozen=True)
class ParticipantRun:
    """What one simulated participant did: condition, temperament, games, each round's
    (sampled) win rate as the app showed it, and whether they reached the end."""

    id: str
    condition: str
    temperament: str
    games: int
    win_rates: tuple[float, ...]
    done: bool


@dataclass(frozen=True)
class SimulationResult:
    """Every simulated participant's run and the total wall time."""

    participants: tuple[ParticipantRun, ...]
    seconds: float


ProgressCallback = Callable[[SimulationProgress], None]


def simulate_study(
    folder: Path,
    participants: int,
    *,
    people: PeopleKind = "mixed",
    seed: int = 0,
    workers: int = 2,
    options: RoundOptions | None = None,
    progress: ProgressCallback | None = None,
    cluster: Cluster = "local",
    address: str | None = None,
) -> SimulationResult:
    """Add `participants` simulated participants to the study in `folder` and run each one's
    session to its end; deterministic for `seed` apart from codes, times and timings.

    `cluster` "ray" runs each visit as a Ray task (`engine.loop.cluster`): the door's steps
    (code, consent, the session's creation) happen here, the visit in memory on Ray, and
    this process saves each participant's session as it comes back (a task may run on a
    machine without the study folder). On the pool each worker writes as it goes.
    """
    from engine.loop.cluster import check_cluster, run_jobs

    started = time.perf_counter()
    check_cluster(cluster)
    temperament(people, np.random.default_rng(0))  # refuses an unknown kind before adding
    study = Study.open(folder)
    added = study.add_participants(participants)
    workers = max(1, min(workers, len(added)))
    if study.settings.explainer != "offline":
        workers, cluster = 1, "local"  # network-bound and rate-limited; keys stay here
    if cluster == "ray":
        runs = _on_ray(study, added, people, seed, options, workers, address, progress)
        return SimulationResult(tuple(runs), time.perf_counter() - started)
    jobs = [
        (str(study.folder), new.participant.id, new.code, people, seed, options) for new in added
    ]
    if workers == 1:
        runs = [simulate_participant(*job, progress=progress) for job in jobs]
    else:
        from engine.loop.parallel import warm_up

        irl = options.irl_settings if options is not None else None
        runs = run_jobs(
            simulate_participant,
            jobs,
            workers,
            progress,
            warm_up=lambda: warm_up(study.settings.world.slip, irl),
        )
    return SimulationResult(tuple(runs), time.perf_counter() - started)


def _at_the_door(
    study: Study, new: NewParticipant, people: PeopleKind, seed: int
) -> tuple[Participant, SimulatedParticipant]:
    """The door's steps for one simulated participant: the code typed as people type it
    (lower case, spaces), waited out if the shared limit says so, consent agreed."""
    participant_id, code = new.participant.id, new.code
    rng = np.random.default_rng([seed, int(participant_id[1:])])
    typed = code.lower() if rng.random() < 0.5 else code.replace("-", " ")
    check = study.check_code(typed)
    while check.wait_seconds > 0:  # another door's wrong codes: wait as a person is told to
        time.sleep(check.wait_seconds)
        check = study.check_code(typed)
    if check.participant is None or check.participant.id != participant_id:
        raise StudyError(f"the code of {participant_id} did not open its session")
    participant = study.record_consent(participant_id, agreed=True)
    simulated = SimulatedParticipant(
        temperament(people, rng), participant.condition, seed=int(rng.integers(2**31))
    )
    return participant, simulated


def simulate_participant(
    folder: str,
    participant_id: str,
    code: str,
    people: PeopleKind,
    seed: int,
    options: RoundOptions | None,
    progress: ProgressCallback | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> ParticipantRun:
    """One simulated participant's whole visit, through the door's calls (a worker's job)."""
    study = Study.open(Path(folder))
    new = NewParticipant(study.participant(participant_id), code)
    participant, simulated = _at_the_door(study, new, people, seed)
    opened = study.open_participant_session(participant)
    try:
        run, _ = visit(
            study.settings, opened.session, opened.save, simulated, options, progress, should_stop
        )
        return run
    finally:
        opened.close()


def visit_in_memory(
    settings: StudySettings,
    session: Session,
    simulated: SimulatedParticipant,
    options: RoundOptions | None,
    progress: ProgressCallback | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> tuple[ParticipantRun, Session]:
    """A visit that writes nothing (a Ray task's job): the run and the last session."""
    return visit(settings, session, lambda _s: None, simulated, options, progress, should_stop)


def _on_ray(
    study: Study,
    added: list[NewParticipant],
    people: PeopleKind,
    seed: int,
    options: RoundOptions | None,
    workers: int,
    address: str | None,
    progress: ProgressCallback | None,
) -> list[ParticipantRun]:
    """The door's steps here, every visit a Ray task, each session saved here on return."""
    from engine.loop.cluster import run_jobs

    jobs, who = [], []
    for new in added:
        participant, simulated = _at_the_door(study, new, people, seed)
        opened = study.open_participant_session(participant)  # made as the door makes it
        session = opened.session
        opened.close()
        jobs.append((study.settings, session, simulated, options))
        who.append(participant)

    def save(index: int, result: tuple[ParticipantRun, Session]) -> None:
        opened = study.open_participant_session(who[index])
        try:
            opened.save(result[1])
        finally:
            opened.close()

    results = run_jobs(
        visit_in_memory, jobs, workers, progress, cluster="ray", address=address, on_result=save
    )
    return [run for run, _ in results]


def _explainer(settings: StudySettings, condition: str) -> Explainer | None:
    """The study's explainer for the `explained` condition (settings from this process's
    environment, as the app reads them); None where no explanation is shown."""
    if condition != "explained":
        return None
    from engine.explanation import make_explainer, resolve_explainer_settings

    return make_explainer(resolve_explainer_settings(settings.explainer, os.environ))


def visit(
    settings: StudySettings,
    session: Session,
    save: Callable[[Session], object],
    simulated: SimulatedParticipant,
    options: RoundOptions | None,
    progress: ProgressCallback | None,
    should_stop: Callable[[], bool] | None,
) -> tuple[ParticipantRun, Session]:
    """Follow the session's status, as the app does, until the participant is done; every
    change goes to `save` (the participant's open session; `study power` keeps them in
    memory). Returns the run and the last session."""
    config = session.world.to_config()
    explainer = _explainer(settings, session.condition)
    extra = 0
    rounds = settings.max_rounds + 1
    while not session_done(session):
        status = session_status(session)
        if status.phase in ("demonstrating", "correcting"):
            if status.needs_a_win:
                extra += 1
                if extra > MAX_EXTRA_GAMES:
                    break  # a participant who never wins leaves the round unfinished
            missing = status.demonstrations_needed - status.demonstrations_given
            for game in simulated.games(
                config,
                missing,
                round_index=status.round,
                first_index=len(session.demonstrations),
            ):
                session = _saved(save, session.with_demonstration(game))
        elif status.phase == "training":
            session = run_round(
                session,
                save=save,
                options=options,
                explainer=explainer,
                should_stop=should_stop,
            )
        elif status.phase == "reviewing":
            session = _saved(save, _with_stage(session, status.round, Stage.REVIEW))
        elif status.phase == "rating":
            session, simulated = _rate(settings, save, session, simulated, status.round)
            if progress is not None:
                progress(SimulationProgress(session.id, status.round, rounds))
        else:  # finished: the closing questions
            last = next(r for r in reversed(session.rounds) if r.rating is not None)
            interview = Interview(
                answers=simulated.interview(last.rating or 1), completed_at=now_iso()
            )
            session = _saved(save, session.changed(interview=interview))
    if progress is not None:
        progress(SimulationProgress(session.id, len(session.rounds) - 1, rounds, finished=True))
    run = ParticipantRun(
        id=session.id,
        condition=session.condition,
        temperament=simulated.temperament,
        games=len(session.demonstrations),
        win_rates=tuple(r.evaluation.win_rate for r in session.rounds if r.evaluation),
        done=session_done(session),
    )
    return run, session


def _rate(
    settings: StudySettings,
    save: Callable[[Session], object],
    session: Session,
    simulated: SimulatedParticipant,
    index: int,
) -> tuple[Session, SimulatedParticipant]:
    """Rate round `index` by the win rate shown, then correct (rounds left) or finish."""
    record = session.rounds[index]
    win_rate = record.evaluation.win_rate if record.evaluation is not None else 0.0
    choice = "correct" if rounds_left(settings, session) > 0 else "finish"
    session = _with_stage(
        session, index, Stage.RATE, rating=simulated.rating(win_rate, index), choice=choice
    )
    session = _saved(save, session)
    if choice == "correct":
        simulated = simulated.after_round(session.rounds[index])
    return session, simulated


def _with_stage(session: Session, index: int, stage: Stage, **fields: Any) -> Session:
    """Round `index` with `stage` added to its stages and `fields` set (as the app's
    `RoundChanged` edit does)."""
    done = list(session.rounds[index].stages_done)
    if stage not in done:
        done.append(stage)
    return session.with_round_changes(index, stages_done=done, **fields)


def _saved(save: Callable[[Session], object], session: Session) -> Session:
    """Save `session` (through the participant's open session); the session saved."""
    save(session)
    return session
