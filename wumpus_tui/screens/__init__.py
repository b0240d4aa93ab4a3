"""The app's screens, one file each, the rule that picks one for a session's status, and the
small roles through which the App calls a screen (instead of asking `hasattr`)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Protocol, runtime_checkable

from textual.screen import Screen

if TYPE_CHECKING:
    from engine.session import Interview, Session, SessionStatus
    from engine.stages import RoundProgress


@runtime_checkable
class FollowsRound(Protocol):
    """A screen that shows the running round (the training screen)."""

    def show_progress(self, info: RoundProgress, losses: Sequence[float]) -> None:
        """Draw one progress event and the losses so far."""
        ...

    def show_cancelled(self, failed: bool = False) -> None:
        """The round stopped: cancelled, or with an error."""
        ...

    def show_stopping(self) -> None:
        """A cancel was asked for: the round stops at its next check."""
        ...


@runtime_checkable
class HoldsTypedInterview(Protocol):
    """A screen holding interview answers typed but not yet in the session."""

    def typed_interview(self, session: Session) -> Interview | None:
        """The interview as typed on the screen, unsaved (the App takes it in before a
        quit's save); None when there is nothing to take in."""
        ...


@runtime_checkable
class PlaysAGame(Protocol):
    """A screen where a game may be under way (the demonstration screen)."""

    @property
    def in_a_game(self) -> bool:
        """A game has been started and not finished (leaving drops it)."""
        ...


@runtime_checkable
class ListsSessions(Protocol):
    """A screen listing the session files (home)."""

    def refresh_entries(self) -> None:
        """Read the folders again."""
        ...


def for_status(session: Session, status: SessionStatus) -> Screen:
    """The screen a session in `status` resumes on (e.g. demonstration 8 of 15).

    An interview without `completed_at` holds answers saved by a quit: it resumes there.
    """
    if status.phase in ("demonstrating", "correcting"):
        from wumpus_tui.screens.demonstration import DemonstrationScreen

        return DemonstrationScreen()
    if status.phase == "training":
        from wumpus_tui.screens.training import TrainingScreen

        return TrainingScreen(status.round)
    if status.phase == "finished" and not status.interview_done:
        from wumpus_tui.screens.interview import InterviewScreen

        return InterviewScreen()
    from wumpus_tui.screens.results import ResultsScreen

    return ResultsScreen(status.round, finished=status.phase == "finished")
