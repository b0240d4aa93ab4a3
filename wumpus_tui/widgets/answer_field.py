"""`AnswerField`: a closing question's answer, wrapped over as many rows as it needs.

Why: a one-line field scrolls sideways and hides the start of a long answer, so a person
could not read back what they wrote. `value` reads and sets the text as `Input.value` does;
a set value leaves the cursor at its end, so typing after a resume adds to the answer.
"""

from __future__ import annotations

from textual.widgets import TextArea


class AnswerField(TextArea):
    """A soft-wrapping, borderless text area for one answer (Enter is the screen's key)."""

    DEFAULT_CSS = """
    AnswerField { height: auto; min-height: 1; max-height: 5; }
    """

    def __init__(self, *, id: str | None = None, placeholder: str = "") -> None:
        super().__init__(
            id=id,
            soft_wrap=True,
            compact=True,
            tab_behavior="focus",
            show_line_numbers=False,
            highlight_cursor_line=False,
            placeholder=placeholder,
        )

    @property
    def value(self) -> str:
        """The answer as typed."""
        return self.text

    @value.setter
    def value(self, text: str) -> None:
        self.load_text(text)
        self.move_cursor(self.document.end)
