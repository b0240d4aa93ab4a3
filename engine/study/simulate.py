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
from engine.loop.pipeline import RoundOptions, run_round
from engine.session.models import Interview, Session
from engine.session.status import session_status
from engine.stages import Stage
from engine.study.errors import StudyError
from engine.study.people import MAX_EXTRA_GAMES, PeopleKind, SimulatedParticipant, temperament
from engine.study.study import Study

if TYPE_CHECKING:
    from engine.explanation.base import Explainer
    from engine.session import OpenSession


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
) -> SimulationResult:
    """Add `participants` simulated participants to the study in `folder` and run each one's
    session to its end; deterministic for `seed` apart from codes, times and timings."""
    started = time.perf_counter()
    temperament(people, np.random.default_rng(0))  # refuses an unknown kind before adding
    study = Study.open(folder)
    added = study.add_participants(participants)
    jobs = [
        (str(study.folder), new.participant.id, new.code, people, seed, options) for new in added
    ]
    workers = max(1, min(workers, len(jobs)))
    if study.settings.explainer != "offline":
        workers = 1  # network-bound and rate-limited; keys stay in this process
    if workers == 1:
        runs = [simulate_participant(*job, progress=progress) for job in jobs]
    else:
        from engine.loop.parallel import run_in_processes, warm_up

        irl = options.irl_settings if options is not None else None
        runs = run_in_processes(
            simulate_participant,
            jobs,
            workers,
            progress,
            warm_up=lambda: warm_up(study.settings.world.slip, irl),
        )
    return SimulationResult(tuple(runs), time.perf_counter() - started)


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
    number = int(participant_id[1:])
    rng = np.random.default_rng([seed, number])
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
    opened = study.open_participant_session(participant)
    try:
        return _visit(study, opened, simulated, options, progress, should_stop)
    finally:
        opened.close()


def _explainer(study: Study, condition: str) -> Explainer | None:
    """The study's explainer for the `explained` condition (settings from this process's
    environment, as the app reads them); None where no explanation is shown."""
    if condition != "explained":
        return None
    from engine.explanation import make_explainer, resolve_explainer_settings

    return make_explainer(resolve_explainer_settings(study.settings.explainer, os.environ))


def _visit(
    study: Study,
    opened: OpenSession,
    simulated: SimulatedParticipant,
    options: RoundOptions | None,
    progress: ProgressCallback | None,
    should_stop: Callable[[], bool] | None,
) -> ParticipantRun:
    """Follow the session's status, as the app does, until the participant is done."""
    session = opened.session
    config = session.world.to_config()
    explainer = _explainer(study, session.condition)
    extra = 0
    rounds = study.settings.max_rounds + 1
    while not study.is_done(session):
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
                session = _saved(opened, session.with_demonstration(game))
        elif status.phase == "training":
            session = run_round(
                session,
                save=opened.save,
                options=options,
                explainer=explainer,
                should_stop=should_stop,
            )
        elif status.phase == "reviewing":
            session = _saved(opened, _with_stage(session, status.round, Stage.REVIEW))
        elif status.phase == "rating":
            session, simulated = _rate(study, opened, session, simulated, status.round)
            if progress is not None:
                progress(SimulationProgress(session.id, status.round, rounds))
        else:  # finished: the closing questions
            last = next(r for r in reversed(session.rounds) if r.rating is not None)
            interview = Interview(
                answers=simulated.interview(last.rating or 1), completed_at=now_iso()
            )
            session = _saved(opened, session.changed(interview=interview))
    if progress is not None:
        progress(SimulationProgress(session.id, len(session.rounds) - 1, rounds, finished=True))
    return ParticipantRun(
        id=session.id,
        condition=session.condition,
        temperament=simulated.temperament,
        games=len(session.demonstrations),
        win_rates=tuple(r.evaluation.win_rate for r in session.rounds if r.evaluation),
        done=study.is_done(session),
    )


def _rate(
    study: Study,
    opened: OpenSession,
    session: Session,
    simulated: SimulatedParticipant,
    index: int,
) -> tuple[Session, SimulatedParticipant]:
    """Rate round `index` by the win rate shown, then correct (rounds left) or finish."""
    record = session.rounds[index]
    win_rate = record.evaluation.win_rate if record.evaluation is not None else 0.0
    choice = "correct" if study.rounds_left(session) > 0 else "finish"
    session = _with_stage(
        session, index, Stage.RATE, rating=simulated.rating(win_rate, index), choice=choice
    )
    session = _saved(opened, session)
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


def _saved(opened: OpenSession, session: Session) -> Session:
    """Save `session` through the participant's open session; the session saved."""
    opened.save(session)
    return session
