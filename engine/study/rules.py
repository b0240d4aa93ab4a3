"""How many rounds a participant may still ask for, from their session and the settings.

Kept apart from `Study` (which owns the folder) so that a visit held in memory (`study
power`, on a machine without the study folder) follows the very same rule; whether a
participant is done is `status.session_done`, for the same reason.
"""

from __future__ import annotations

from engine.session.models import Session
from engine.session.status import session_status
from engine.study.settings import StudySettings


def rounds_left(settings: StudySettings, session: Session) -> int:
    """Corrective rounds the participant may still ask for after the current round
    (0 at the study's last round: the results offer 'finish' only)."""
    status = session_status(session)
    if status.phase == "finished":
        return 0
    return max(0, settings.max_rounds - status.round)
