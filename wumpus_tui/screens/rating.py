"""`RatingScreen`: how successful the agent seems, 1 to 7, asked before each choice."""

from __future__ import annotations

from typing import ClassVar

from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widgets import Footer, Static

SCALE = (
    "1  not at all successful",
    "2",
    "3",
    "4  half and half",
    "5",
    "6",
    "7  completely successful",
)


class RatingScreen(ModalScreen[int | None]):
    """Press 1-7; Escape closes without rating (nothing changes)."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("1", "rate(1)", "Rate", key_display="1-7"),
        *(Binding(str(n), f"rate({n})", f"Rate {n}", show=False) for n in range(2, 8)),
        Binding("escape", "dismiss(None)", "Back", key_display="esc"),
    ]

    def __init__(self, round_index: int, choice: str) -> None:
        super().__init__()
        self.round_index = round_index
        self.choice = choice

    def compose(self) -> ComposeResult:
        """The question and the scale."""
        then = (
            "Then you give 5 corrective demonstrations."
            if self.choice == "correct"
            else "Then a few closing questions."
        )
        with Vertical(classes="dialog"):
            yield Static(f"Round {self.round_index}: your rating", classes="dialog-title")
            yield Static("How successful does the agent seem to you?")
            yield Static("\n".join(SCALE), classes="scale")
            yield Static(f"Press a number from 1 to 7. {then}", classes="dialog-keys")
        yield Footer(compact=True)

    def action_rate(self, value: int) -> None:
        """Close with the rating."""
        self.dismiss(value)
