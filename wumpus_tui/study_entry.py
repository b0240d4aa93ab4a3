"""What a study's door asks the study from its screens' threads: check a typed code, store
the consent and open the participant's session; and what the participant is told when that
fails (plain words; the details go to the researcher's log).

Why apart from `study_door`: the screens call these from thread workers, and the door's
`StudyDoor` builds the screens; one module each way keeps the imports running one way.
The calls are slow (one scrypt per check, the study's lock, a session file made on the
first join) so they never run on the event loop; each returns the message for the screen
that asked (`wumpus_tui.messages`), which its handler acts on.
"""

from __future__ import annotations

import contextlib
import traceback
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from textual.message import Message

    from engine.study import Participant
    from wumpus_tui.messages import CodeChecked
    from wumpus_tui.study_door import StudyDoor

TROUBLE_TEXT = (
    "Your session cannot be opened just now. Nothing you did is lost. Please tell the researcher."
)
"""What a participant is told when their files cannot be used (the details: the log)."""
CHECK_TROUBLE_TEXT = "Your code cannot be checked just now. Please tell the researcher."
"""What a participant is told when the study's files cannot be read to check a code."""


def check_code(door: StudyDoor, typed: str) -> CodeChecked:
    """Check a typed code (in a thread: one scrypt per participant, the study's lock); what
    the code screen is told. A study that cannot be read says so in plain words and logs
    why."""
    from wumpus_tui.messages import CodeChecked

    try:
        return CodeChecked(door.study.check_code(typed))
    except Exception as error:  # the door must answer whatever failed; the log says what
        log_for_researcher(door, "A code could not be checked:\n" + traceback.format_exc())
        return CodeChecked(None, participant_words(error, CHECK_TROUBLE_TEXT))


def enter_study(door: StudyDoor, participant: Participant, agreed: bool | None) -> Message:
    """Store the consent (`agreed` True or False; None: given before) and, unless declined,
    open the participant's own session (created on the first join). Runs in a thread (the
    study's lock, the session's file); returns the message for the screen that asked.
    """
    from wumpus_tui.messages import ConsentDeclined, ParticipantEntered

    try:
        if agreed is False:
            door.study.record_consent(participant.id, False)
            return ConsentDeclined()
        if agreed:
            participant = door.study.record_consent(participant.id, True)
        return ParticipantEntered(door.study.open_participant_session(participant))
    except Exception as error:  # the participant is told plainly; the researcher's log says what
        log_for_researcher(door, f"Participant {participant.id}:\n" + traceback.format_exc())
        words = participant_words(error, TROUBLE_TEXT)
        return ConsentDeclined(words) if agreed is False else ParticipantEntered(None, words)


def participant_words(error: BaseException, otherwise: str) -> str:
    """What a participant is told about `error`: the study's words when it wrote them for
    a participant (e.g. "your session is open in another window"), else `otherwise`; never
    a path or a traceback (a researcher's message names files)."""
    from engine.study import StudyError

    if isinstance(error, StudyError) and str(error) != error.details:
        return str(error)
    return otherwise


def log_for_researcher(door: StudyDoor, text: str) -> None:
    """Write `text` to the study's log (a participant never sees it); failures are ignored:
    the participant's message does not depend on it."""
    from wumpus_tui.error_log import write_log

    with contextlib.suppress(OSError):
        write_log(door.log_folder, text)
