"""Messages the App's workers post from their threads, handled on the event loop.

Why one module: thread workers never touch widgets; they post these, and only the App's
handlers change state and screens (harlequin's habit), so every cross-thread signal is listed
here. The round worker's carry its `RoundRun`, so the App ignores a run it no longer listens
to (a session closed while its round still ran must not be written by anything later); a
study's door posts what its code and consent checks found.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from textual.message import Message

if TYPE_CHECKING:
    from engine.session import OpenSession, Session
    from engine.stages import RoundProgress
    from engine.study import CodeCheck
    from wumpus_tui.round_worker import RoundRun


class RoundProgressed(Message):
    """The round pipeline moved on; a newer one replaces an unhandled older one."""

    def __init__(self, run: RoundRun, info: RoundProgress, losses: tuple[float, ...]) -> None:
        super().__init__()
        self.run = run
        self.info = info
        self.losses = losses
        """Every training loss reported so far (the sparkline)."""

    def can_replace(self, message: Message) -> bool:
        """A fresh progress report makes a stale one worthless (bounded queue under load)."""
        return isinstance(message, RoundProgressed)


class RoundAdvanced(Message):
    """A stage finished: `session` is the new value; the App saves it and makes it current."""

    def __init__(self, run: RoundRun, session: Session) -> None:
        super().__init__()
        self.run = run
        self.session = session


class RoundFinished(Message):
    """The round's pipeline finished every stage (each was posted as a `RoundAdvanced`)."""

    def __init__(self, run: RoundRun) -> None:
        super().__init__()
        self.run = run


class RoundCancelled(Message):
    """The user cancelled the round; the demonstrations and finished stages are saved."""

    def __init__(self, run: RoundRun) -> None:
        super().__init__()
        self.run = run


class RoundFailed(Message):
    """The round's pipeline raised; `error` is shown on the error screen."""

    def __init__(self, run: RoundRun, error: BaseException, details: str) -> None:
        super().__init__()
        self.run = run
        self.error = error
        self.details = details
        """The traceback (for the log, never the screen)."""


class CodeChecked(Message):
    """A study's door checked a typed code in its thread: `check` is the study's answer, or
    None when the check itself failed (`trouble`: what the participant is told)."""

    def __init__(self, check: CodeCheck | None, trouble: str | None = None) -> None:
        super().__init__()
        self.check = check
        self.trouble = trouble


class ParticipantEntered(Message):
    """A study's door opened the participant's own session (`current`, locked), or could
    not: `trouble` is what they are told (the details are in the study's log)."""

    def __init__(self, current: OpenSession | None, trouble: str | None = None) -> None:
        super().__init__()
        self.current = current
        self.trouble = trouble


class ConsentDeclined(Message):
    """A study's door stored that the participant declined (or could not: `trouble`)."""

    def __init__(self, trouble: str | None = None) -> None:
        super().__init__()
        self.trouble = trouble
