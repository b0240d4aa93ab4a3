"""`HelpScreen`: every key of the screen below, read from its live bindings, plus the basics.

Why read the bindings: a hand-written list drifts from the code; this one cannot.
"""

from __future__ import annotations

from typing import ClassVar

from rich.table import Table
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Vertical, VerticalScroll
from textual.screen import ModalScreen, Screen
from textual.widgets import Footer, Static

from wumpus_tui.screens.base import wumpus_app

KEY_NAMES = {
    "left": "←",
    "right": "→",
    "up": "↑",
    "down": "↓",
    "enter": "Enter",
    "escape": "Esc",
    "question_mark": "?",
    "space": "Space",
    "plus": "+",
    "minus": "-",
    "equals_sign": "=",
    "tab": "Tab",
    "shift+tab": "Shift+Tab",
    "home": "Home",
    "end": "End",
    "pageup": "PgUp",
    "pagedown": "PgDn",
    "left_square_bracket": "[",
    "right_square_bracket": "]",
}

HIDDEN_ACTIONS = frozenset(
    {"scroll_left", "scroll_right", "page_left", "page_right", "copy_text", "scroll_home_x"}
)
"""Widget actions that only matter with wide content or a mouse: listing them buries the
keys people came for (sideways scrolling, copying a selection)."""

WIDGET_WORDS = {
    "Focus Next": "Next panel",
    "Focus Previous": "Previous panel",
    "Scroll Up": "Scroll up",
    "Scroll Down": "Scroll down",
    "Scroll Home": "To the top",
    "Scroll End": "To the end",
    "Select": "Open",
}
"""Textual's own binding descriptions, in the words of the rest of the app."""


def key_name(key: str) -> str:
    """How a key is written for people: arrows as arrows, ctrl+q as Ctrl+Q."""
    if key in KEY_NAMES:
        return KEY_NAMES[key]
    if key.startswith("ctrl+"):
        return "Ctrl+" + key[5:].upper()
    return key.upper() if key.startswith("f") and key[1:].isdigit() else key


def keys_of(screen: Screen) -> list[tuple[str, str]]:
    """(keys, what they do) for every active binding of `screen`, grouped by action.

    The actions shown in the footer come first: they are what the user came for; a focused
    widget's own keys (scrolling, focus) follow.
    """
    groups: dict[tuple[int, str], tuple[list[str], str]] = {}
    shown: dict[tuple[int, str], bool] = {}
    for key, active in screen.active_bindings.items():
        binding = active.binding
        hidden = binding.action.rsplit(".", 1)[-1] in HIDDEN_ACTIONS
        if key.startswith(("super+", "ctrl+page")) or hidden:
            continue  # a GUI key no terminal sends, or a key nobody here needs
        description = binding.tooltip or binding.description or binding.action.replace("_", " ")
        description = WIDGET_WORDS.get(description, description)
        group = (id(active.node), binding.action)
        entry = groups.setdefault(group, ([], description))
        entry[0].append(key_name(key))
        shown[group] = shown.get(group, False) or binding.show

    def family(group: tuple[int, str]) -> tuple[int, str]:
        """Bindings of one action with different arguments, e.g. the four moves."""
        return group[0], group[1].split("(")[0]

    family_shown: dict[tuple[int, str], bool] = {}
    for group, is_shown in shown.items():
        family_shown[family(group)] = family_shown.get(family(group), False) or is_shown
    # Footer keys first, and a family (left, down, right, up) stays together.
    order = sorted(groups, key=lambda group: not family_shown[family(group)])
    return [(" / ".join(groups[g][0]), groups[g][1]) for g in order]


def rules_text(max_steps: int, confirm_endings: bool = False) -> str:
    """The game's rules and scoring (DESIGN §3), in the words of the game screen, with the
    session's own step limit and whether an ending move asks first."""
    from wumpus_tui.game_words import MONSTER, SCORING, limit_text

    ask = (
        "A move into a hole or onto the monster asks first: the same key again makes it. "
        if confirm_endings
        else ""
    )
    return (
        "Guide A (you, or the agent) from S to G. A hole (H) or the monster (M) ends the "
        f"game. {MONSTER} To wait a turn, walk into the edge of the map. {ask}{SCORING} "
        f"{limit_text(max_steps).removesuffix('.')} (out of moves)."
    )


READING = (
    "Won, Eaten, Hole, Timed out: the share of the agent's test games that ended each way "
    "(Timed out: out of moves, the agent never got there). Mean score: its average score "
    "per game. The chart: what the agent's reward depends on; a longer bar counts more. "
    "✓ means it pulls the agent the way the game rewards (toward the goal, away from holes "
    "and the monster), ✗ the wrong way; weak, mixed or unclear: no clear pull. Rounds so "
    "far: the same figures for every round, and your rating of it."
)
"""How to read the results screen's figures and chart."""


class HelpScreen(ModalScreen[None]):
    """The list of keys; Escape or ? closes it (nothing is lost)."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("escape,question_mark,enter", "close", "Close help", key_display="esc"),
    ]

    def __init__(self, below: Screen) -> None:
        super().__init__()
        self.below = below

    def compose(self) -> ComposeResult:
        """The table of keys and a reminder that nothing needs a mouse."""
        table = Table(box=None, show_header=False, pad_edge=False)
        table.add_column("keys", style="bold", no_wrap=True)
        table.add_column("action")
        for keys, description in keys_of(self.below):
            table.add_row(keys, description)
        actions = [active.binding.action for active in self.below.active_bindings.values()]
        playing = any(action.startswith("move(") for action in actions)
        if playing and not {"next_game", "train"} & set(actions):  # hidden until a game ends
            table.add_row("Space / Enter", "Next game (once a game has ended)")
            table.add_row("x", "Leave that game out of learning (again: take it back)")
            table.add_row("g", "Your games: leave any out, or take that back")
        with Vertical(classes="dialog help-dialog"):
            yield Static(
                "Keys  (the game's rules and how to read the results follow: ↓ or PgDn)",
                classes="dialog-title",
            )
            with VerticalScroll():
                yield Static(table)
                yield Static(
                    "Everything is done with the keyboard. Your work is saved after "
                    "every game and every training stage.",
                    classes="help-note",
                )
                yield Static("The game", classes="help-section")
                session = wumpus_app(self).session
                steps = session.world.max_steps if session is not None else 100
                asks = session is not None and session.loop.confirm_endings
                yield Static(rules_text(steps, asks), id="help-rules", markup=False)
                yield Static("Reading the results", classes="help-section")
                yield Static(READING, id="help-reading", markup=False)
        yield Footer(compact=True)

    def action_close(self) -> None:
        """Back to the screen below."""
        self.dismiss(None)
