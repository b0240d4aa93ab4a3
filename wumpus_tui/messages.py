"""Messages the App's round worker posts from its thread, handled on the event loop.

Why one module: thread workers never touch widgets; they post these, and only the App's
handlers change state and screens (harlequin's habit), so every cross-thread signal is listed
here. Each carries its `RoundRun`, so the App ignores a run it no longer listens to (a session
closed while its round still ran must not be written by anything later).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from textual.message import Message

if TYPE_CHECKING:
    from engine.session import Session
    from engine.stages import RoundProgress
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
