"""The app's screens, one file each, and the rule that picks one for a session's status."""

from __future__ import annotations

from typing import TYPE_CHECKING

from textual.screen import Screen

if TYPE_CHECKING:
    from engine.session import Session, SessionStatus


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
