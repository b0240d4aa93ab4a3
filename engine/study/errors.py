"""`StudyError`: a study folder, its settings or its participants cannot be used as asked.

Two audiences read it: the researcher at the command line (the message names the file and
the problem) and, at the participant's door, a person who must never see a path or a
traceback (`participant_message`). Both are plain words.
"""

from __future__ import annotations

from pathlib import Path

from engine.errors import WumpusError
from engine.session.errors import printable

PARTICIPANT_TROUBLE = (
    "Your session cannot be opened just now. Nothing you did is lost. Please tell the researcher."
)
"""What a participant is told when their own files cannot be used (details: the log)."""


class StudyError(WumpusError):
    """A study file is missing, unreadable or invalid, or a study action cannot be done.

    `path` is the file concerned (None when there is none), `problem` the reason in plain
    words. `str(error)` is for whoever asked (the researcher at the command line; for
    `open_participant_session`, the participant); `details` keeps what the researcher's log
    needs when the message was written for a participant.
    """

    def __init__(
        self,
        problem: str,
        *,
        path: Path | str | None = None,
        message: str | None = None,
        details: str | None = None,
    ) -> None:
        self.path = Path(path) if path is not None else None
        self.problem = problem
        if message is None:
            where = f"Study file {printable(str(self.path))}: " if self.path is not None else ""
            message = f"{where}{problem}"
        self.details = details if details is not None else message
        super().__init__(message)
