"""Studies (DESIGN §15): a folder of settings, participants with codes, and their sessions.

The layer above the loop: a notebook can run a study's bookkeeping without the TUI. `Study`
is the entry point (`Study.create` / `Study.open`); the participant's door (`study join`)
uses `check_code`, `record_consent`, `open_participant_session` and `is_done`; the
researcher uses `add_participants` and `status`, and `engine.study.simulate` /
`engine.study.report` for pilots and results.
"""

from engine.study.codes import normalise_code
from engine.study.errors import StudyError
from engine.study.participants import NewParticipant, Participant
from engine.study.settings import StudySettings
from engine.study.status import ParticipantStatus
from engine.study.study import CodeCheck, Study

__all__ = [
    "CodeCheck",
    "NewParticipant",
    "Participant",
    "ParticipantStatus",
    "Study",
    "StudyError",
    "StudySettings",
    "normalise_code",
]
