"""`ErrorScreen`: a failure said in plain words, with the technical details below for helpers."""

from __future__ import annotations

from typing import ClassVar

from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Vertical, VerticalScroll
from textual.screen import ModalScreen
from textual.widgets import Footer, Static


class ErrorScreen(ModalScreen[None]):
    """Shows what went wrong and that the saved work is safe; closing it changes nothing."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("enter,escape", "close", "Close", key_display="⏎/esc"),
    ]

    def __init__(self, title: str, message: str, details: str = "") -> None:
        super().__init__()
        self.title_text = title
        self.message = message
        self.details = details

    def compose(self) -> ComposeResult:
        """Title, message, details (scrollable)."""
        with Vertical(classes="dialog error-dialog"):
            yield Static(self.title_text, classes="dialog-title", markup=False)
            yield Static(self.message, markup=False)
            if self.details:
                with VerticalScroll(classes="error-details"):
                    yield Static(self.details, markup=False)
        yield Footer(compact=True)

    def action_close(self) -> None:
        """Back to where the user was."""
        self.dismiss(None)
