"""The line printed after the app has quit: where the session stands and how to go on.

Why: after `q` the terminal is left blank; an older user (or one whose SSH window was closed)
should not have to guess whether the work was kept, or that a game in progress was not.
"""

from __future__ import annotations

from collections.abc import Sequence

from textual.screen import ModalScreen, Screen

from engine.session import Session, session_status
from wumpus_tui.episode import game_heading
from wumpus_tui.screens import PlaysAGame


def session_screen(stack: Sequence[Screen]) -> Screen | None:
    """The screen the user works on, under any dialog or help opened above it."""
    return next((screen for screen in reversed(stack) if not isinstance(screen, ModalScreen)), None)


def farewell_text(session: Session | None, screen: Screen | None) -> str | None:
    """The text for `session` as the user left it on `screen` (None without a session)."""
    if session is None:
        return None
    status = session_status(session)
    in_a_game = isinstance(screen, PlaysAGame) and screen.in_a_game
    unfinished = " The game you had started was not kept." if in_a_game else ""
    if status.phase == "finished" and status.interview_done:
        # Nothing is left to go on with (issue 13): say where to read it again instead.
        how = "Run wumpus-tui to read its results again; a new session starts with n."
    else:
        how = "Run wumpus-tui to go on where you stopped."
    where = status.describe()
    if status.phase in ("demonstrating", "correcting"):  # the game screen's own heading
        where = game_heading(session)
    return f'Saved "{session.name}": {where}.{unfinished}\n{how}'
