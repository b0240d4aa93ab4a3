"""`GamesScreen`: every game of the session, and which ones the agent learns from (DESIGN §9).

A person who played a game carelessly (a misclick, a game left to stall) leaves it out here,
and can take that back. Keyboard only: arrows choose, x or Enter changes, Esc goes back.
"""

from __future__ import annotations

from typing import ClassVar

from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Vertical
from textual.widgets import Footer, OptionList, Static
from textual.widgets.option_list import Option

from wumpus_tui.games import GameRow, game_rows, toggle_note
from wumpus_tui.screens.base import WumpusScreen
from wumpus_tui.session_edits import GameExclusionChanged
from wumpus_tui.widgets.marked_list import MarkedOptionList

INTRO = (
    "Leave out a game you did not mean (a wrong key, a game left to stall): the agent will "
    "not learn from it. Games already used by a trained round stay used there; leaving one "
    "out keeps it from ever being drawn again."
)


class GamesScreen(WumpusScreen[None]):
    """The session's games, one a line; x or Enter leaves one out or takes it back."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("x", "toggle", "Leave out / take back"),
        Binding("escape,g", "back", "Back", key_display="esc"),
    ]

    def __init__(self) -> None:
        super().__init__()
        self.saving = False
        """The App has not yet saved the last change: an x typed before it answers is
        dropped (it would be read against the list as it was)."""

    def compose(self) -> ComposeResult:
        """Heading, what leaving out does, the list, and the last change in words."""
        yield Static("Your games", classes="heading")
        with Vertical(id="games"):
            yield Static(INTRO, classes="intro")
            yield MarkedOptionList(id="games-list")
            yield Static("", id="games-note", markup=False)
        yield Footer(compact=True)

    def on_mount(self) -> None:
        """Fill the list; the last game is highlighted (the one just played)."""
        games = self.query_one("#games-list", OptionList)
        self._fill()
        games.highlighted = max(games.option_count - 1, 0) if games.option_count else None
        games.focus()

    def rows(self) -> list[GameRow]:
        """The rows as they stand in the session now."""
        return game_rows(self.session)

    def _fill(self) -> None:
        games = self.query_one("#games-list", MarkedOptionList)
        highlighted = games.highlighted
        games.clear_options()
        rows = self.rows()
        if rows:
            games.add_options(Option(row.text(), id=row.demo_id) for row in rows)
            games.highlighted = highlighted
        else:
            games.add_option(Option("No games yet", disabled=True))

    def on_option_list_option_selected(self, event: OptionList.OptionSelected) -> None:
        """Enter on a game changes it, like x."""
        event.stop()
        self.action_toggle()

    def action_toggle(self) -> None:
        """Leave the highlighted game out, or take that back; saved at once."""
        games = self.query_one("#games-list", MarkedOptionList)
        option = games.highlighted_option
        if option is None or option.id is None:
            return
        demo = self.session.demonstration(option.id)
        if self.saving:
            return  # read against the list as it was, it would ask for the same change again
        self.saving = True

        def saved(error: str | None) -> None:
            self.saving = False
            if error is not None:
                return  # not on disk, so nothing changed (the error is on screen)
            row = next(row for row in self.rows() if row.demo_id == demo.id)
            games.set_prompt(games.get_option_index(demo.id), row.text())
            self.query_one("#games-note", Static).update(toggle_note(self.session, row))

        self.wumpus.post_message(GameExclusionChanged(self, demo.id, not demo.excluded, saved))

    def action_back(self) -> None:
        """Back to the screen this list was opened from."""
        self.wumpus.pop_screen()
