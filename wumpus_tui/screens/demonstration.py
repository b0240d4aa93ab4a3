"""`DemonstrationScreen`: the user plays one episode after another; each is saved when it ends.

The screen owns the episode model (`LiveEpisode`) and hands the grid widget what to draw;
when the round has all its demonstrations the App moves on to training. After each game the
finished board stays on screen until Space or Enter: move keys typed ahead (key repeat, a
laggy SSH link) must not become the first moves of the next game, which the learner would
read as intended.

A move that would certainly end the game (into a hole, onto the monster's cell) asks first
when the session says so (`loop.confirm_endings`, `episode.EndingGuard`); the question is
never a step. After `STALL_WAITS` waits in a row the screen says, once a game, what a game
left standing teaches the agent.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, ClassVar

from textual import events
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Horizontal, Vertical
from textual.widgets import Footer, Static

from engine.session import session_status
from wumpus_tui.episode import (
    STALL_WAITS,
    YOUR_OUTCOME_WORDS,
    EndingGuard,
    LiveEpisode,
    episode_seed,
    game_heading,
)
from wumpus_tui.game_words import (
    LEGEND,
    MONSTER,
    NEEDS_A_WIN,
    SCORING,
    STALL_NOTICE,
    limit_text,
)
from wumpus_tui.reminders import reminder_text
from wumpus_tui.screens.base import WumpusScreen
from wumpus_tui.session_edits import GameExclusionChanged, GameFinished
from wumpus_tui.widgets.legend import Legend
from wumpus_tui.widgets.world_grid import MOVE_KEYS, WorldGrid

if TYPE_CHECKING:
    from engine.demonstrations import Demonstration

MOVE_KEY_NAMES = frozenset(key for keys in MOVE_KEYS.values() for key in keys.split(","))
"""Every key that moves (it answers the ending question; any other key withdraws it)."""


class DemonstrationScreen(WumpusScreen[None]):
    """One game after another ("Round 0 · Game 9 · 8 of 15 counted"): arrows, WASD or hjkl
    move; r starts the game again."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("space,enter", "next_game", "Next game"),
        Binding("space,enter", "train", "Teach agent"),  # short: the footer fits 60 columns
        Binding("r", "restart", "Restart game"),
        Binding("x", "exclude", "Leave out"),
        Binding("x", "include", "Take back"),
        Binding("g", "games", "Games"),
        # Not in the footer (room at 60 columns); help lists it.
        Binding("escape", "leave", "Home", show=False, tooltip="Home screen (asks first)"),
        Binding("q", "quit_game", "Save & quit"),
    ]

    def __init__(self) -> None:
        super().__init__()
        self.attempt = 0
        self.last_outcome = "—"
        self.game_over = False
        self.round_complete = False
        self.saving = False
        """The App has not yet saved the finished game or its exclusion: Space, x and g
        typed before it answers are dropped (read against the session without the change),
        as moves typed ahead of a finished board are."""
        self.last_demo_id: str | None = None
        """The game that just ended (the one `x` leaves out), while its board is shown."""
        self.guard = EndingGuard(enabled=self.session.loop.confirm_endings)
        """Asks before a move that would certainly end the game (the session's setting)."""
        self.stall_told = False
        """This game's stall notice was shown (it is said once a game)."""
        self._alerts_shown: tuple[str, bool] | None = None
        """What the question and the notice last said (None: not drawn yet)."""
        self.episode = self._new_episode()

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        """Offer "Next game" while a finished game is on screen ("Teach agent" after the
        round's last), "Restart" only during a game."""
        if action == "next_game":
            return self.game_over and not self.round_complete and not self.saving
        if action == "train":
            return self.round_complete and not self.saving
        if action == "restart":
            return not self.game_over
        if action in ("exclude", "include"):
            demo = self._last_demo()
            excluded = action == "include"
            return demo is not None and demo.excluded == excluded and not self.saving
        if action == "games":
            return self.game_over and not self.saving
        return True

    @property
    def in_a_game(self) -> bool:
        """A game has been started and not finished (leaving would drop it)."""
        return bool(self.episode.steps) and not self.game_over

    def _last_demo(self) -> Demonstration | None:
        """The finished game on screen, while its board is shown."""
        if not self.game_over or self.last_demo_id is None:
            return None
        try:
            return self.session.demonstration(self.last_demo_id)
        except KeyError:
            return None

    def _new_episode(self) -> LiveEpisode:
        """A fresh episode, seeded by the session and how many came before it."""
        app = self.wumpus
        session = self.session
        seed = episode_seed(app.seed, session.loop.seed, len(session.demonstrations), self.attempt)
        self.guard.withdraw()
        self.stall_told = False
        return LiveEpisode.start(session.world.to_config(), seed)

    def compose(self) -> ComposeResult:
        """Heading, the grid, the side panel with counts, the last outcome and the legend."""
        yield Static(id="demo-heading", classes="heading")
        with Horizontal(id="demo-body"):
            with Vertical(id="grid-box"):
                yield WorldGrid(self.episode.state, id="grid")
            with Vertical(id="demo-panel"):
                yield Static(id="demo-steps")
                yield Static(id="demo-ask", classes="demo-alert", markup=False)
                yield Static(id="demo-stall", classes="demo-alert", markup=False)
                yield Static(id="demo-last")
                yield Legend(LEGEND, id="legend")
                yield Static(self._goal_text(), id="demo-goal")
                yield Static(NEEDS_A_WIN, id="demo-needs-win", markup=False)
                reminder = self._reminder()
                if reminder:
                    yield Static(reminder, id="demo-reminder", markup=False)
        yield Footer(compact=True)

    def _reminder(self) -> str:
        """In a corrective round of an `explained` session: what the last round asked for."""
        session = self.session
        index = session_status(session).round - 1
        if session.condition != "explained" or not 0 <= index < len(session.rounds):
            return ""
        explanation = session.rounds[index].explanation
        return reminder_text(index, explanation.recommendations) if explanation else ""

    def _goal_text(self) -> str:
        slip = self.session.world.slip
        text = (
            "Guide A to G without falling into a hole or meeting the monster. "
            f"{MONSTER} To wait a turn, walk into the edge of the map.\n"
            f"{SCORING} {limit_text(self.session.world.max_steps)}"
        )
        if slip > 0:
            text += f"\nThe ice is slippery: about {slip:.0%} of moves go a random way."
        return text

    def on_mount(self) -> None:
        """Show the counts; the grid has the focus (it owns the movement keys)."""
        self.query_one(WorldGrid).focus()
        self.last_outcome = self._resumed_outcome()
        self._show_alerts()
        self._show_counts()

    def _resumed_outcome(self) -> str:
        """On a resume, the session's last game (not "—" when games were played)."""
        session = self.session
        if not session.demonstrations:
            return "—"
        demo = session.demonstrations[-1]
        return f"{session.game_label(demo.id)}, {self._outcome_words(demo)}"

    @staticmethod
    def _outcome_words(demo: Demonstration) -> str:
        """ "you reached the goal after 6 steps (score +44)"."""
        return (
            f"you {YOUR_OUTCOME_WORDS[demo.outcome]} after {demo.length} "
            f"step{'s' if demo.length != 1 else ''} (score {demo.return_:+.0f})"
        )

    def on_screen_resume(self) -> None:
        """Back from the games list: an exclusion may have changed what the round needs."""
        if self.game_over:
            after = session_status(self.session)
            self.round_complete = after.phase not in ("demonstrating", "correcting")
            self._show_counts()
            self._show_last()
        self.refresh_bindings()

    def _show_counts(self, steps_only: bool = False) -> None:
        """Update the panel; during a game only the step line changes (a key must be fast)."""
        slipped = "  (the ice slipped!)" if self.episode.slipped else ""
        taken, limit = len(self.episode.steps), self.episode.config.max_steps
        self.query_one("#demo-steps", Static).update(
            f"Steps this game: {taken} · {limit - taken} left{slipped}"
        )
        if steps_only:
            return
        heading = game_heading(self.session, self._last_demo())
        self.query_one("#demo-heading", Static).update(heading)
        self.query_one("#demo-last", Static).update(f"Last game: {self.last_outcome}")
        self.query_one("#demo-needs-win").display = session_status(self.session).needs_a_win
        self.set_class(bool(self.session.demonstrations), "-played")

    def on_key(self, event: events.Key) -> None:
        """A key that does not move withdraws the ending question (and does what it does);
        a move typed on a finished board says, in bold, what Space does."""
        moves = event.key in MOVE_KEY_NAMES
        if not moves and self.guard.withdraw():
            self._show_alerts()
        if moves and self.game_over and not self.saving:
            self.query_one("#demo-last", Static).update(
                f"Last game: {self.last_outcome}\n[b]{self._next()}[/b]"
            )

    def on_world_grid_moved(self, message: WorldGrid.Moved) -> None:
        """One step; when the episode ends, save it and start the next (or train)."""
        message.stop()
        if self.game_over:
            return  # the grid offers no moves on a finished board (`on_key` says what Space does)
        move = self.guard.press(self.episode, message.action)
        if not move:  # asked, or withdrawn: not a step, nothing drawn from the world
            self._show_alerts()
            return
        ended = self.episode.move(message.action)
        grid = self.query_one(WorldGrid)
        if not ended and self.episode.waits_in_a_row >= STALL_WAITS and not self.stall_told:
            self.stall_told = True
        self._show_alerts()
        if not ended:
            grid.state = self.episode.state
            self._show_counts(steps_only=True)
            return
        # The App numbers, adds and saves the game; until it answers, Space, x and g do nothing.
        self.game_over = self.saving = True
        self.last_demo_id = None  # the game before: it is no longer the one on screen
        grid.state = self.episode.state
        self.query_one("#demo-last", Static).update("Last game: saving…")
        self.refresh_bindings()
        self.wumpus.post_message(GameFinished(self, self.episode, then=self._game_saved))

    def _game_saved(self, error: str | None) -> None:
        """The App added the game (kept even if the save failed: the error is shown)."""
        self.saving = False
        session = self.session
        demo = session.demonstrations[-1]
        self.last_demo_id = demo.id
        saved = "Saved." if error is None else "Not saved yet (see the message)."
        self.last_outcome = f"{session.game_label(demo.id)}, {self._outcome_words(demo)}. {saved}"
        # The last game of the round stays on screen too: training starts on Space.
        self.round_complete = session_status(session).phase not in ("demonstrating", "correcting")
        self._show_counts()
        self._show_last()
        self.refresh_bindings()

    def _show_alerts(self) -> None:
        """The ending question while it is asked; the stall notice until the game ends.

        Called on every step: the widgets change only when what they say does (a key must
        be fast)."""
        question = self.guard.question
        stalled = self.stall_told and not self.game_over and self.episode.outcome is None
        if (question, stalled) == self._alerts_shown:
            return
        self._alerts_shown = (question, stalled)
        ask = self.query_one("#demo-ask", Static)
        ask.update(question)
        ask.display = bool(question)
        stall = self.query_one("#demo-stall", Static)
        stall.update(STALL_NOTICE)
        stall.display = stalled
        self.set_class(bool(question) or stalled, "-alert")  # at 60x20 it takes the rules' room

    def _show_last(self) -> None:
        """The finished game's line, whether it is left out, and what Space does."""
        demo = self._last_demo()
        out = ""
        if demo is not None and demo.excluded:
            out = "\nLeft out: the agent will not learn from this game (x takes it back)."
        self.query_one("#demo-last", Static).update(
            f"Last game: {self.last_outcome}{out}\n{self._next()}"
        )

    def _next(self) -> str:
        """What Space does now, in words."""
        if self.round_complete:
            return "That was the last game of this round. Press Space to teach the agent."
        return "Press Space for the next game."

    def action_train(self) -> None:
        """After the round's last game: on to training (the game is already saved)."""
        if self.round_complete and not self.saving:
            self.wumpus.show_phase()

    def action_next_game(self) -> None:
        """Leave the finished board and start the next game."""
        if not self.game_over or self.round_complete or self.saving:
            return
        self.game_over = False
        self.attempt = 0
        self.episode = self._new_episode()
        self.query_one(WorldGrid).state = self.episode.state
        self._show_alerts()
        self._show_counts()
        self.refresh_bindings()

    def _set_excluded(self, excluded: bool) -> None:
        """Leave the finished game out of learning, or take that back; saved at once."""
        demo = self._last_demo()
        if demo is None or self.saving:
            return
        self.saving = True
        self.wumpus.post_message(
            GameExclusionChanged(self, demo.id, excluded, then=self._exclusion_saved)
        )

    def _exclusion_saved(self, error: str | None) -> None:
        """Saved: show what the round now needs (a failure changed nothing, and is shown)."""
        self.saving = False
        if error is None:
            after = session_status(self.session)
            self.round_complete = after.phase not in ("demonstrating", "correcting")
            self._show_counts()
            self._show_last()
        self.refresh_bindings()  # the keys held back while saving are offered again

    def action_exclude(self) -> None:
        """x after a game: the agent does not learn from it (it stays in the file, marked)."""
        self._set_excluded(True)

    def action_include(self) -> None:
        """x again: take the exclusion back."""
        self._set_excluded(False)

    def action_games(self) -> None:
        """The list of the session's games (leave games out, or take them back)."""
        from wumpus_tui.screens.games import GamesScreen

        self.wumpus.push_screen(GamesScreen())

    def action_leave(self) -> None:
        """Esc: back to the home screen, always after asking (over SSH an arrow key can
        arrive as Esc plus bytes; a second Esc answers no)."""
        self._ask_then(self.wumpus.go_home, "Leave for the home screen?", "Leave", always=True)

    async def action_quit_game(self) -> None:
        """q: save and quit; during a game, only after asking."""
        self._ask_then(self.wumpus.action_quit, "Quit now?", "Quit")

    def _ask_then(
        self, then: Callable[[], object], title: str, yes: str, *, always: bool = False
    ) -> None:
        """Do `then` at once between games (unless `always`); during a game, after a yes."""
        if not self.in_a_game and not always:
            then()
            return
        from wumpus_tui.screens.confirm import ConfirmScreen

        def answered(leave: bool | None) -> None:
            if leave:
                then()

        message = (
            "The game you have started is not kept. Every finished game is saved."
            if self.in_a_game
            else "Every finished game is saved; you can come back to this session later."
        )
        self.wumpus.push_screen(ConfirmScreen(title, message, yes=yes, no="Keep playing"), answered)

    def action_restart(self) -> None:
        """Throw the unfinished game away and start it again (finished games are kept)."""
        if self.game_over:
            return
        self.attempt += 1
        self.episode = self._new_episode()
        self.query_one(WorldGrid).state = self.episode.state
        self._show_alerts()
        self._show_counts()
