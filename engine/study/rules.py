"""Where a participant stands against the study's rules, from their session and the settings.

Kept apart from `Study` (which owns the folder) so that a visit held in memory (`study
power`, on a machine without the study folder) follows the very same rules.
"""

from __future__ import annotations

from engine.session.models import Session
from engine.session.status import session_status
from engine.study.settings import StudySettings


def session_done(session: Session) -> bool:
    """True when the participant has nothing left to do: the session finished (a round
    chose 'finish': at the study's last round it is the only choice) and its closing
    questions were saved. The door then shows the farewell."""
    status = session_status(session)
    return status.phase == "finished" and status.interview_done


def rounds_left(settings: StudySettings, session: Session) -> int:
    """Corrective rounds the participant may still ask for after the current round
    (0 at the study's last round: the results offer 'finish' only)."""
    status = session_status(session)
    if status.phase == "finished":
        return 0
    return max(0, settings.max_rounds - status.round)
