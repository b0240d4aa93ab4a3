"""`NoticeScreen`: a message that stays until the person has read it and pressed a key.

Why not a toast: a toast goes by on its own, and an older user who looked away (or whose
SSH link lagged) never learns that the answers were saved or that the round had finished.
"""

from __future__ import annotations

from typing import ClassVar

from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widgets import Footer, Static


class NoticeScreen(ModalScreen[None]):
    """A title and a message; Enter, Space or Esc closes it (nothing else changes)."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("enter,space,escape", "close", "OK", key_display="⏎"),
    ]

    def __init__(self, title: str, message: str) -> None:
        super().__init__()
        self.title_text = title
        self.message = message

    def compose(self) -> ComposeResult:
        """The message and the key that closes it, in words."""
        with Vertical(classes="dialog"):
            yield Static(self.title_text, classes="dialog-title", markup=False)
            yield Static(self.message, id="notice-message", markup=False)
            yield Static("Enter: OK", classes="dialog-keys")
        yield Footer(compact=True)

    def action_close(self) -> None:
        """Back to the screen below."""
        self.dismiss(None)
