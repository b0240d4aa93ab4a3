"""`MarkedOptionList`: an option list whose highlighted row carries a `›`, not only a colour.

Why: with NO_COLOR, a monochrome terminal or a plain-text view, a highlight drawn only as a
colour (or bold) marks nothing; an older user then cannot tell which session Enter would open
(issue 13). Only the list that has the focus shows its marker: with two lists on a screen
(home: sessions and examples) two markers left Enter's target unclear.
"""

from __future__ import annotations

from collections.abc import Iterable

from rich.text import Text
from textual import events
from textual.content import Content
from textual.visual import VisualType
from textual.widgets import OptionList
from textual.widgets.option_list import Option

MARKER = "› "
GUTTER = "  "
"""Every prompt starts with two cells: `› ` on the highlighted row, blank on the others."""


def with_gutter(prompt: VisualType, marked: bool) -> VisualType:
    """The prompt after the marker's two cells (Content and Text stay literal)."""
    head = MARKER if marked else GUTTER
    if isinstance(prompt, Content):  # outside text, kept literal (wumpus_tui.plain)
        return Content(head) + prompt
    if isinstance(prompt, Text):
        return Text(head) + prompt
    if isinstance(prompt, str):
        return head + prompt
    return prompt


class MarkedOptionList(OptionList):
    """An `OptionList` that draws `› ` before the highlighted option while it has the focus
    (public API only)."""

    def __init__(self, *args: object, **kwargs: object) -> None:
        # Set first: OptionList's constructor adds its options through `add_options`.
        self._plain: list[VisualType] = []
        self._marked: int | None = None
        self._focused = False
        super().__init__(*args, **kwargs)  # type: ignore[arg-type]

    def on_mount(self) -> None:
        """Follow the highlight."""
        self.watch(self, "highlighted", self._mark, init=False)

    def on_focus(self, event: events.Focus) -> None:
        """The focus came here: the marker shows on the highlighted option."""
        self._focused = True
        self._mark(self.highlighted)

    def on_blur(self, event: events.Blur) -> None:
        """The focus left: no marker here (the focused list has it)."""
        self._focused = False
        self._mark(self.highlighted)

    def clear_options(self) -> MarkedOptionList:
        """As `OptionList.clear_options`; forgets the prompts too."""
        self._plain = []
        self._marked = None
        return super().clear_options()

    def add_options(self, new_options: Iterable[object]) -> MarkedOptionList:  # type: ignore[override]
        """As `OptionList.add_options`, each prompt after the marker's gutter."""
        options: list[object] = []
        for item in new_options:
            if isinstance(item, Option):
                self._plain.append(item.prompt)
                item = Option(with_gutter(item.prompt, False), id=item.id, disabled=item.disabled)
            elif isinstance(item, str | Text):
                self._plain.append(item)
                item = with_gutter(item, False)
            options.append(item)
        super().add_options(options)  # type: ignore[arg-type]
        self._mark(self.highlighted)
        return self

    def set_prompt(self, index: int, prompt: VisualType) -> None:
        """Change one option's text (the marker stays where it is)."""
        self._plain[index] = prompt
        self.replace_option_prompt_at_index(index, with_gutter(prompt, index == self._marked))

    def _mark(self, highlighted: int | None) -> None:
        """Move the `›` to the highlighted option (none while the list lacks the focus)."""
        if not self._focused:
            highlighted = None
        for index, marked in ((self._marked, False), (highlighted, True)):
            if index is not None and index < len(self._plain) and index < self.option_count:
                self.replace_option_prompt_at_index(index, with_gutter(self._plain[index], marked))
        self._marked = highlighted
