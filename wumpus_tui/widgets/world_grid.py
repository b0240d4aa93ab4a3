"""`WorldGrid`: the one focusable widget that draws the world, line by line, from a `GridState`.

Drawn with `render_line` and component classes (Textual's checker example) so a key press
redraws only strips, fast; letters carry the meaning (A agent, M monster, H hole, G goal) and
colours only repeat it, so it reads in monochrome, under NO_COLOR and for colour-blind users.
"""

from __future__ import annotations

from typing import ClassVar

from rich.segment import Segment
from rich.style import Style
from textual.binding import Binding, BindingType
from textual.geometry import Size
from textual.message import Message
from textual.reactive import reactive
from textual.strip import Strip
from textual.widget import Widget

from wumpus_tui.episode import GridState

MOVE_KEYS = {0: "left,a,h", 1: "down,s,j", 2: "right,d,l", 3: "up,w,k"}
"""Arrows, WASD and hjkl for each action (0 left, 1 down, 2 right, 3 up)."""


CELL_SIZES: dict[str, tuple[tuple[int, int], ...]] = {
    "small": ((5, 2), (3, 1), (2, 1)),
    "normal": ((7, 3), (3, 1), (2, 1)),
    "large": ((11, 5), (5, 2), (3, 2)),
}
"""(width, height) of a cell by terminal size and map (4x4, 8x8, 16x16): a 16x16 map in
large cells is 32 rows, inside a 40-row terminal with the heading and footer."""


def cell_kind(state: GridState, cell: int) -> tuple[str, str]:
    """The component class and the letter of one cell."""
    world_map = state.world_map
    if cell == state.agent and cell == state.monster:
        return "both", "X"
    if cell == state.agent:
        return "agent", "A"
    if cell == state.monster:
        return "monster", "M"
    if cell in world_map.holes:
        return "hole", "H"
    if cell == world_map.goal:
        return "goal", "G"
    if cell == world_map.start:
        return "start", "S"
    if cell in world_map.track:
        return "track", "+"
    return "ice", "·"


class WorldGrid(Widget, can_focus=True):
    """The grid; with `interactive` it turns movement keys into `WorldGrid.Moved` messages."""

    COMPONENT_CLASSES: ClassVar[set[str]] = {
        f"world-grid--{kind}"
        for kind in ("ice", "track", "hole", "goal", "start", "agent", "monster", "both")
    }
    DEFAULT_CSS = """
    WorldGrid { width: auto; height: auto; }
    WorldGrid .world-grid--ice { background: #2f5f8f; color: #dfefff; }
    WorldGrid .world-grid--track { background: #4f6f8f; color: #ffffff; }
    WorldGrid .world-grid--hole { background: #101010; color: #ff6060; text-style: bold; }
    WorldGrid .world-grid--goal { background: #2e8b57; color: #ffffff; text-style: bold; }
    WorldGrid .world-grid--start { background: #2f5f8f; color: #dfefff; }
    WorldGrid .world-grid--agent { background: #ffd700; color: #000000; text-style: bold; }
    WorldGrid .world-grid--monster { background: #b22222; color: #ffffff; text-style: bold; }
    WorldGrid .world-grid--both { background: #8b0000; color: #ffff00; text-style: bold; }
    """
    BINDINGS: ClassVar[list[BindingType]] = [
        # The footer shows the arrows only (room at 80 columns); help lists WASD and hjkl.
        Binding(MOVE_KEYS[0], "move(0)", "Move", key_display="←↓↑→", tooltip="Move left"),
        Binding(MOVE_KEYS[1], "move(1)", "Down", show=False, tooltip="Move down"),
        Binding(MOVE_KEYS[2], "move(2)", "Right", show=False, tooltip="Move right"),
        Binding(MOVE_KEYS[3], "move(3)", "Up", show=False, tooltip="Move up"),
    ]

    state: reactive[GridState | None] = reactive(None)

    class Moved(Message):
        """The user pressed a movement key (the screen decides what it means)."""

        def __init__(self, action: int) -> None:
            super().__init__()
            self.action = action

    def __init__(
        self,
        state: GridState | None = None,
        *,
        interactive: bool = True,
        id: str | None = None,
    ) -> None:
        super().__init__(id=id)
        self.interactive = interactive
        self.set_reactive(WorldGrid.state, state)

    def watch_state(self, old: GridState | None, new: GridState | None) -> None:
        """A new map changes the size (a relayout); a move only redraws the strips."""
        old_map = old.world_map if old is not None else None
        new_map = new.world_map if new is not None else None
        if old_map != new_map:
            self.refresh(layout=True)

    def cell_size(self) -> tuple[int, int]:
        """(width, height) of one cell in characters: big on the 4x4 map, small on big maps;
        smaller below 80x24, larger from 110x36 (a larger grid is easier to read)."""
        rows = self.state.world_map.nrow if self.state is not None else 4
        # The App marks its size class for the stylesheet; the grid reads the same mark.
        size = "small" if self.app.has_class("-small") else "normal"
        size = "large" if self.app.has_class("-large") else size
        return CELL_SIZES[size][0 if rows <= 4 else 1 if rows <= 8 else 2]

    def get_content_width(self, container: Size, viewport: Size) -> int:
        """The grid's width: columns times cell width."""
        if self.state is None:
            return 0
        return self.state.world_map.ncol * self.cell_size()[0]

    def get_content_height(self, container: Size, viewport: Size, width: int) -> int:
        """The grid's height: rows times cell height."""
        if self.state is None:
            return 0
        return self.state.world_map.nrow * self.cell_size()[1]

    def render_line(self, y: int) -> Strip:
        """One line of the grid: each cell a block of its colour with its letter in the middle."""
        state = self.state
        if state is None:
            return Strip.blank(self.size.width)
        width, height = self.cell_size()
        row, inner = divmod(y, height)
        world_map = state.world_map
        if row >= world_map.nrow:
            return Strip.blank(self.size.width)
        middle = inner == height // 2
        segments: list[Segment] = []
        for col in range(world_map.ncol):
            kind, letter = cell_kind(state, world_map.cell(row, col))
            style: Style = self.get_component_rich_style(f"world-grid--{kind}")
            text = letter.center(width) if middle else " " * width
            segments.append(Segment(text, style))
        return Strip(segments, world_map.ncol * width)

    def action_move(self, action: int) -> None:
        """Report a movement key to the screen."""
        if self.interactive:
            self.post_message(self.Moved(action))

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        """Movement keys only where the grid is played (not in the replay), and not on a
        finished board: the footer then has room for what comes next."""
        if action == "move":
            return self.interactive and (self.state is None or self.state.outcome is None)
        return True
