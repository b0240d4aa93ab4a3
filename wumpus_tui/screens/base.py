"""`WumpusScreen`: a screen that reaches the App as the typed `WumpusApp`.

Why: screens call the App's methods (open a session, show the next phase, push a screen) and
post it what the user did (`session_edits`); typed, a misspelt method is caught by the
checker instead of by a person at the keyboard. The App is
imported for annotations only (the App imports the screens).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, TypeVar, cast

from textual.dom import DOMNode
from textual.screen import Screen

if TYPE_CHECKING:
    from engine.session import Session
    from wumpus_tui.app import WumpusApp

ResultType = TypeVar("ResultType")


def wumpus_app(node: DOMNode) -> WumpusApp:
    """The running App of `node`, typed (for modal screens and widgets of this app)."""
    return cast("WumpusApp", node.app)


class WumpusScreen(Screen[ResultType]):
    """A screen of this app: `wumpus` is the App, `session` the open session."""

    @property
    def wumpus(self) -> WumpusApp:
        """The App, typed."""
        return wumpus_app(self)

    @property
    def session(self) -> Session:
        """The open session (a session's screens exist only while one is open)."""
        session = self.wumpus.session
        if session is None:
            raise RuntimeError("no session is open")
        return session
