"""`TooSmallScreen`: covers the app while the terminal is below the minimum size.

Why: a layout squeezed below its minimum is unreadable and looks broken; a plain sentence
saying what to do is better. It goes away by itself when the window grows.
"""

from __future__ import annotations

from textual.app import App, ComposeResult
from textual.screen import ModalScreen
from textual.widgets import Static

MIN_WIDTH, MIN_HEIGHT = 60, 20
"""Below this the layout cannot be read; 80x24 is the size it is designed for."""


def size_class(width: int, height: int) -> str:
    """'small' below 80x24, 'large' from 110x36 (room for a bigger grid), else 'normal'."""
    if width < 80 or height < 24:
        return "small"
    if width >= 110 and height >= 36:
        return "large"
    return "normal"


def follow_size(app: App[object], changed: bool, width: int, height: int) -> None:
    """Mark `app` `-small` (below 80x24) or `-large` (from 110x36) for the stylesheet when its
    size class `changed`, and cover everything with a clear message while the terminal is
    below the minimum."""
    size = size_class(width, height)
    if changed:
        app.set_class(size == "small", "-small")
        app.set_class(size == "large", "-large")
        app.refresh_bindings()
        for grid in app.query("WorldGrid"):
            grid.refresh(layout=True)
    small = width < MIN_WIDTH or height < MIN_HEIGHT
    screen = app.screen
    if small and not isinstance(screen, TooSmallScreen):
        app.push_screen(TooSmallScreen(MIN_WIDTH, MIN_HEIGHT))
    elif small and isinstance(screen, TooSmallScreen):
        screen.show_size(width, height)
    elif not small and isinstance(screen, TooSmallScreen):
        app.pop_screen()


class TooSmallScreen(ModalScreen[None]):
    """ "Make the window larger" with the current and the needed size."""

    def __init__(self, min_width: int, min_height: int) -> None:
        super().__init__()
        self.min_width = min_width
        self.min_height = min_height

    def compose(self) -> ComposeResult:
        """One centred message."""
        yield Static(id="too-small-message")

    def on_mount(self) -> None:
        """Show the size now."""
        self.show_size(self.app.size.width, self.app.size.height)

    def show_size(self, width: int, height: int) -> None:
        """Update the message with the terminal's size."""
        self.query_one("#too-small-message", Static).update(
            f"This window is {width} x {height} characters.\n"
            f"Wumpus TUI needs at least {self.min_width} x {self.min_height} "
            "(80 x 24 is best).\n\n"
            "Please make the window larger.\n"
            "Your work is saved. Press q to quit."
        )
