"""`StudyEndScreen`: the last thing a study participant reads: done, declined, or trouble.

Why a screen and not only the words printed after quitting: in a browser tab (the study's
web door) nothing printed is seen, and an older participant should read, in the window they
are looking at, that they are finished and may close it.
"""

from __future__ import annotations

from typing import ClassVar, Literal

from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Vertical
from textual.widgets import Footer, Static

from wumpus_tui.screens.base import WumpusScreen

EndKind = Literal["done", "declined", "trouble"]
"""Why the door ends here: the study is finished, the consent declined, or a session that
cannot be opened."""


class StudyEndScreen(WumpusScreen[None]):
    """A title and a message; Enter or q closes the window (q saves first, as everywhere)."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("enter", "app.quit", "Close", key_display="⏎"),
    ]

    def __init__(self, title: str, message: str, *, kind: EndKind) -> None:
        super().__init__()
        self.title_text = title
        self.message = message
        self.kind = kind

    def compose(self) -> ComposeResult:
        """The title, the message and the key that closes, in words."""
        with Vertical(id="study-end", classes=f"study-{self.kind}"):
            yield Static(self.title_text, classes="title", markup=False)
            yield Static(self.message, id="study-end-message", markup=False)
        yield Footer(compact=True)
