"""`Legend`: the grid's letters, one item after another, lines broken between items only.

Why: a fixed two-line text wrapped by the terminal split an item in two at 60x20 ("G goal  S"
over "start"); this widget lays its items out for the width it has now, on every resize.
"""

from __future__ import annotations

from collections.abc import Sequence

from rich.text import Text
from textual.app import RenderResult
from textual.geometry import Size
from textual.widget import Widget

SEPARATOR = "  "


def legend_lines(items: Sequence[str], width: int) -> list[str]:
    """`items` joined by two spaces, a new line before an item that would not fit in `width`
    (an item longer than the width gets a line of its own)."""
    lines: list[str] = []
    line = ""
    for item in items:
        candidate = f"{line}{SEPARATOR}{item}" if line else item
        if line and len(candidate) > width:
            lines.append(line)
            line = item
        else:
            line = candidate
    if line:
        lines.append(line)
    return lines


class Legend(Widget):
    """The grid's letters ("A you", "M monster", ...), laid out for the current width."""

    DEFAULT_CSS = """
    Legend { height: auto; width: 1fr; }
    """

    def __init__(self, items: Sequence[str], *, id: str | None = None) -> None:
        super().__init__(id=id)
        self.items = tuple(items)

    def render(self) -> RenderResult:
        """The lines for the width the widget has now."""
        return Text("\n".join(legend_lines(self.items, max(self.content_size.width, 1))))

    def get_content_height(self, container: Size, viewport: Size, width: int) -> int:
        """As many rows as the lines need at `width`."""
        return len(legend_lines(self.items, max(width, 1)))
