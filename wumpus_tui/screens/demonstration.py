"""`DemonstrationScreen`: the user plays one episode after another; each is saved when it ends.

The screen owns the episode model (`LiveEpisode`) and hands the grid widget what to draw;
when the round has all its demonstrations the App moves on to training. After each game the
finished board stays on screen until Space or Enter: move keys typed ahead (key repeat, a
laggy SSH link) must not become the first moves of the next game, which the learner would
read as intended.
"""

from __future__ import annotations

from typing import ClassVar

from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Horizontal, Vertical
from textual.screen import Screen
from textual.widgets import Footer, Static

from engine.session import session_status
from wumpus_tui.episode import YOUR_OUTCOME_WORDS, LiveEpisode, episode_seed
from wumpus_tui.reminders import reminder_text
from wumpus_tui.widgets.world_grid import WorldGrid

LEGEND = "A you  M monster  H hole  G goal  S start\n+ monster's path  · ice  X caught"
"""The grid's letters (two lines of at most 44 columns: the panel's width at 80x24)."""


class DemonstrationScreen(Screen[None]):
    """Demonstration k of n: arrows, WASD or hjkl move; r starts the episode again."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("space,enter", "next_game", "Next game"),
        Binding("space,enter", "train", "Teach the agent"),
        Binding("r", "restart", "Restart game"),
    ]

    def __init__(self) -> None:
        super().__init__()
        self.attempt = 0
        self.last_outcome = "—"
        self.game_over = False
        self.round_complete = False
        self.episode = self._new_episode()

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        """Offer "Next game" while a finished game is on screen ("Teach the agent" after the
        round's last), "Restart" only during a game."""
        if action == "next_game":
            return self.game_over and not self.round_complete
        if action == "train":
            return self.round_complete
        if action == "restart":
            return not self.game_over
        return True

    def _new_episode(self) -> LiveEpisode:
        """A fresh episode, seeded by the session and how many came before it."""
        app = self.app
        session = app.session
        seed = episode_seed(app.seed, session.loop.seed, len(session.demonstrations), self.attempt)
        return LiveEpisode.start(session.world.to_config(), seed)

    def compose(self) -> ComposeResult:
        """Heading, the grid, the side panel with counts, the last outcome and the legend."""
        yield Static(id="demo-heading", classes="heading")
        with Horizontal(id="demo-body"):
            with Vertical(id="grid-box"):
                yield WorldGrid(self.episode.state, id="grid")
            with Vertical(id="demo-panel"):
                yield Static(id="demo-steps")
                yield Static(id="demo-last")
                yield Static(LEGEND, id="legend")
                yield Static(self._goal_text(), id="demo-goal")
                reminder = self._reminder()
                if reminder:
                    yield Static(reminder, id="demo-reminder", markup=False)
        yield Footer(compact=True)

    def _reminder(self) -> str:
        """In a corrective round of an `explained` session: what the last round asked for."""
        session = self.app.session
        index = session_status(session).round - 1
        if session.condition != "explained" or not 0 <= index < len(session.rounds):
            return ""
        explanation = session.rounds[index].explanation
        return reminder_text(index, explanation.recommendations) if explanation else ""

    def _goal_text(self) -> str:
        slip = self.app.session.world.slip
        text = (
            "Guide A to G without falling into a hole or meeting the monster. "
            "To wait a turn, walk into the edge of the map."
        )
        if slip > 0:
            text += f"\nThe ice is slippery: about {slip:.0%} of moves go a random way."
        return text

    def on_mount(self) -> None:
        """Show the counts; the grid has the focus (it owns the movement keys)."""
        self.query_one(WorldGrid).focus()
        self._show_counts()

    def _show_counts(self, steps_only: bool = False) -> None:
        """Update the panel; during a game only the step line changes (a key must be fast)."""
        slipped = "  (the ice slipped!)" if self.episode.slipped else ""
        self.query_one("#demo-steps", Static).update(
            f"Steps this game: {len(self.episode.steps)}{slipped}"
        )
        if steps_only:
            return
        status = session_status(self.app.session)
        given, needed = status.demonstrations_given, status.demonstrations_needed
        kind = "Demonstration" if status.round == 0 else "Corrective demonstration"
        # While a finished board is on screen the heading still names that game.
        number, done = (given, " (finished)") if self.game_over else (given + 1, "")
        self.query_one("#demo-heading", Static).update(
            f"Round {status.round} · {kind} {min(number, needed)} of {needed}{done}"
        )
        self.query_one("#demo-last", Static).update(f"Last game: {self.last_outcome}")

    def on_world_grid_moved(self, message: WorldGrid.Moved) -> None:
        """One step; when the episode ends, save it and start the next (or train)."""
        message.stop()
        if self.game_over:
            self.query_one("#demo-last", Static).update(
                f"Last game: {self.last_outcome}\n[b]{self._next()}[/b]"
            )
            return
        ended = self.episode.move(message.action)
        grid = self.query_one(WorldGrid)
        if not ended:
            grid.state = self.episode.state
            self._show_counts(steps_only=True)
            return
        app = self.app
        session = app.session
        status = session_status(session)
        demo = self.episode.to_demonstration(
            session.next_demonstration_id(), status.round, app.clock
        )
        app.record_demonstration(demo)
        self.last_outcome = (
            f"you {YOUR_OUTCOME_WORDS[demo.outcome]} after {demo.length} "
            f"step{'s' if demo.length != 1 else ''} (score {demo.return_:+.0f}). Saved."
        )
        after = session_status(session)
        # The last game of the round stays on screen too: training starts on Space.
        self.round_complete = after.phase not in ("demonstrating", "correcting")
        self.game_over = True
        grid.state = self.episode.state
        self._show_counts()
        self.query_one("#demo-last", Static).update(
            f"Last game: {self.last_outcome}\n{self._next()}"
        )
        self.refresh_bindings()

    def _next(self) -> str:
        """What Space does now, in words."""
        if self.round_complete:
            return "That was the last game of this round. Press Space to teach the agent."
        return "Press Space for the next game."

    def action_train(self) -> None:
        """After the round's last game: on to training (the game is already saved)."""
        if self.round_complete:
            self.app.show_phase()

    def action_next_game(self) -> None:
        """Leave the finished board and start the next game."""
        if not self.game_over or self.round_complete:
            return
        self.game_over = False
        self.attempt = 0
        self.episode = self._new_episode()
        self.query_one(WorldGrid).state = self.episode.state
        self._show_counts()
        self.refresh_bindings()

    def action_restart(self) -> None:
        """Throw the unfinished game away and start it again (finished games are kept)."""
        if self.game_over:
            return
        self.attempt += 1
        self.episode = self._new_episode()
        self.query_one(WorldGrid).state = self.episode.state
        self._show_counts()
