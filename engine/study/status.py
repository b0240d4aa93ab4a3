"""Where every participant of a study stands (`wumpus-tui study status`, DESIGN §15).

Derived from the participants file and each session file as they are now (nothing is
stored about it), like a session's own status: a participant who declined, one who has not
started, one in round k, one done, or one whose file cannot be read (and why).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any

from engine.session.errors import SessionError

if TYPE_CHECKING:
    from engine.session import Session
    from engine.study.participants import Participant
    from engine.study.study import Study


@dataclass(frozen=True)
class ParticipantStatus:
    """One participant's line of the status.

    `stage` is 'not started', 'declined', 'round k' (k the round being worked on), 'done',
    or 'unreadable' (then `error` says why). `last_win_rate` is the agent's win rate in the
    participant's last evaluated round; `rated` whether that round is rated; `last_seen` the
    session file's modification time (ISO 8601, UTC).
    """

    id: str
    condition: str
    assigned: str
    consent: str
    stage: str
    games: int = 0
    rounds: int = 0
    last_win_rate: float | None = None
    rated: bool = False
    interview_done: bool = False
    last_seen: str | None = None
    error: str | None = None

    def to_json(self) -> dict[str, Any]:
        """The status as plain JSON values (`study status --json`)."""
        return asdict(self)


PARALLEL_FROM = 40
"""Participants from which `study_status` reads the session files in worker processes."""


def session_done(session: Session) -> bool:
    """True when the participant has nothing left to do: the session finished (a round
    chose 'finish': at the study's last round it is the only choice) and its closing
    questions were saved (`Study.is_done`)."""
    from engine.session import session_status

    status = session_status(session)
    return status.phase == "finished" and status.interview_done


def participant_status(
    participant: Participant, session: Session | None, modified: float | None
) -> ParticipantStatus:
    """The status of one participant from their session (None: none yet)."""
    base = {
        "id": participant.id,
        "condition": participant.condition,
        "assigned": participant.assigned,
        "consent": participant.consent,
    }
    if session is None:
        stage = "declined" if participant.consent == "declined" else "not started"
        return ParticipantStatus(**base, stage=stage)
    from engine.session import session_status

    evaluated = [r for r in session.rounds if r.evaluation is not None]
    last = evaluated[-1] if evaluated else None
    interview = session.interview
    stage = "done" if session_done(session) else f"round {session_status(session).round}"
    return ParticipantStatus(
        **base,
        stage=stage,
        games=len(session.demonstrations),
        rounds=len(evaluated),
        last_win_rate=last.evaluation.win_rate if last is not None else None,  # type: ignore[union-attr]
        rated=last is not None and last.rating is not None,
        interview_done=interview is not None and interview.completed_at is not None,
        last_seen=_iso(modified),
    )


def _iso(timestamp: float | None) -> str | None:
    if timestamp is None:
        return None
    return datetime.fromtimestamp(timestamp, UTC).replace(microsecond=0).isoformat()


def study_status(study: Study, *, workers: int = 2) -> list[ParticipantStatus]:
    """Every participant's status, in the order added (one bad file never stops it).

    Reading and validating a session file is most of the time (tens of ms for a file of
    three rounds), so a large study's files are read by `workers` processes
    (`engine.loop.parallel`), each taking every `workers`-th participant.
    """
    participants = study.participants()
    folder = str(study.sessions_dir)
    if workers < 2 or len(participants) < PARALLEL_FROM:
        return statuses_of(folder, participants)
    from engine.loop.parallel import run_in_processes

    jobs = [(folder, participants[start::workers]) for start in range(workers)]
    parts = run_in_processes(statuses_of, jobs, workers, None)
    by_id = {row.id: row for part in parts for row in part}
    return [by_id[p.id] for p in participants]


def statuses_of(
    sessions_dir: str,
    participants: list[Participant],
    progress: Any = None,
    should_stop: Any = None,
) -> list[ParticipantStatus]:
    """The statuses of `participants`, from their files in `sessions_dir` as they are now
    (also a worker's job: `progress` and `should_stop` are the pool's, unused)."""
    from engine.session import SessionStore

    store = SessionStore(Path(sessions_dir))
    out = []
    for participant in participants:
        path = store.path_for(participant.id)
        if not (path.exists() or path.is_symlink()):
            out.append(participant_status(participant, None, None))
            continue
        try:
            modified = path.stat().st_mtime
            session = store.load(path)
        except (SessionError, OSError) as error:
            out.append(
                ParticipantStatus(
                    id=participant.id,
                    condition=participant.condition,
                    assigned=participant.assigned,
                    consent=participant.consent,
                    stage="unreadable",
                    error=str(error),
                )
            )
            continue
        out.append(participant_status(participant, session, modified))
    return out
