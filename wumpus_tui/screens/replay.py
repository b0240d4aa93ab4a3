"""`ReplayScreen`: the learned policy plays, step by step, with pause, speed and next episode.

Episodes are sampled in the world with the round's policy (seeded, so a replay repeats); a
tally of outcomes shows how the agent does over several games.
"""

from __future__ import annotations

from collections import Counter
from typing import ClassVar

import numpy as np
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Horizontal, Vertical
from textual.timer import Timer
from textual.widgets import Footer, Static

from engine.simulation import play_episode
from wumpus_tui.episode import OUTCOME_WORDS, GridState, replay_frames
from wumpus_tui.game_words import LEGEND as GAME_LEGEND
from wumpus_tui.screens.base import WumpusScreen
from wumpus_tui.widgets.legend import Legend
from wumpus_tui.widgets.world_grid import WorldGrid

SPEEDS = (1.0, 2.0, 4.0, 8.0, 16.0)
"""Steps per second the speed keys cycle through."""
LEGEND = ("A agent", *GAME_LEGEND[1:])
"""The grid's letters as the game's legend has them, but the agent is not "you" here."""


class ReplayScreen(WumpusScreen[None]):
    """Watch the agent; Escape goes back to the results (nothing is lost)."""

    BINDINGS: ClassVar[list[BindingType]] = [
        # One word, the one the key does now: the footer must fit 60 columns.
        Binding("space,p", "pause", "Pause", tooltip="Pause or play"),
        Binding("space,p", "play", "Play", tooltip="Pause or play"),
        # One footer entry for both speed keys, so the footer fits 80 columns.
        Binding(
            "plus,equals_sign,right_square_bracket",
            "faster",
            "Speed",
            key_display="+/-",
            tooltip="Faster",
        ),
        Binding("minus,left_square_bracket", "slower", "Slower", show=False),
        Binding("n", "next_episode", "Next", tooltip="Next game"),
        Binding("escape,b", "back", "Back", key_display="esc"),
    ]

    def __init__(self, round_index: int) -> None:
        super().__init__()
        self.round_index = round_index
        app = self.wumpus
        session = app.session
        assert session is not None  # watched from a round's results
        self.config = session.world.to_config()
        self.policy = np.asarray(session.rounds[round_index].policy, dtype=np.int64)
        self.rng = np.random.default_rng([app.seed, session.loop.seed, round_index, 7])
        self.tally: Counter[str] = Counter()
        self.episode_number = 0
        self.frames: list[GridState] = []
        self.frame = 0
        self.outcome = ""
        remembered = app.ui_settings.replay_speed
        self.speed_index = min(range(len(SPEEDS)), key=lambda i: abs(SPEEDS[i] - remembered))
        self.paused = not app.replay_autoplay
        self.timer: Timer | None = None

    def compose(self) -> ComposeResult:
        """Heading, the grid, the panel with the step, speed and tally."""
        yield Static(f"Round {self.round_index}: the agent plays", classes="heading")
        with Horizontal(id="replay-body"):
            with Vertical(id="grid-box"):
                yield WorldGrid(interactive=False, id="grid")
            with Vertical(id="replay-panel"):
                yield Static(id="replay-step")
                yield Static(id="replay-speed")
                yield Static(id="replay-tally")
                yield Legend(LEGEND, id="legend")
        yield Footer(compact=True)

    def on_mount(self) -> None:
        """The first episode, and the animation timer."""
        self._next_episode()
        self.timer = self.set_interval(1 / SPEEDS[self.speed_index], self._tick, pause=self.paused)

    def _next_episode(self) -> None:
        demo = play_episode(self.config, self.policy, self.rng)
        self.frames = replay_frames(demo, self.config.world_map)
        self.frame = 0
        self.episode_number += 1
        self.outcome = demo.outcome
        self._draw()

    def _tick(self) -> None:
        """One step of the animation; after the last, count the outcome and start another."""
        if self.frame < len(self.frames) - 1:
            self.frame += 1
            if self.frame == len(self.frames) - 1:
                self.tally[self.outcome] += 1
            self._draw()
        else:
            self._next_episode()

    def _draw(self) -> None:
        grid = self.query_one(WorldGrid)
        grid.state = self.frames[self.frame]
        last = len(self.frames) - 1
        # The length only once the game is over: "step 0 of 2" would give the ending away.
        line = f"Game {self.episode_number}, step {self.frame}"
        if self.frame == last:
            line += f" (the last)\nThe agent {OUTCOME_WORDS[self.outcome]}."
        self.query_one("#replay-step", Static).update(line)
        state = "paused" if self.paused else "playing"
        self.query_one("#replay-speed", Static).update(
            f"Speed: {SPEEDS[self.speed_index]:g} "
            f"step{'' if SPEEDS[self.speed_index] == 1 else 's'} a second ({state})"
        )
        tally = self.tally
        self.query_one("#replay-tally", Static).update(
            f"Games finished: {sum(tally.values())}\n"
            f"  won {tally['goal']}   eaten {tally['eaten']}\n"
            f"  holes {tally['hole']}   out of moves {tally['timeout']}"
        )

    def _restart_timer(self) -> None:
        if self.timer is not None:
            self.timer.stop()
        self.timer = self.set_interval(1 / SPEEDS[self.speed_index], self._tick, pause=self.paused)

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        """Space says "Pause" while playing and "Play" while paused."""
        if action == "pause":
            return not self.paused
        if action == "play":
            return self.paused
        return True

    def action_play(self) -> None:
        """Go on after a pause."""
        self.action_pause()

    def action_pause(self) -> None:
        """Pause or go on."""
        self.paused = not self.paused
        self.refresh_bindings()
        if self.timer is not None:
            if self.paused:
                self.timer.pause()
            else:
                self.timer.resume()
        self._draw()

    def action_faster(self) -> None:
        """More steps a second."""
        self._set_speed(min(self.speed_index + 1, len(SPEEDS) - 1))

    def action_slower(self) -> None:
        """Fewer steps a second."""
        self._set_speed(max(self.speed_index - 1, 0))

    def _set_speed(self, index: int) -> None:
        """Change the speed and remember it for the next time (a preference of the person)."""
        self.speed_index = index
        settings = self.wumpus.ui_settings
        settings.replay_speed = SPEEDS[index]
        settings.save(self.wumpus.settings_path)
        self._restart_timer()
        self._draw()

    def action_next_episode(self) -> None:
        """Skip to a new game (the unfinished one is not counted)."""
        self._next_episode()

    def action_back(self) -> None:
        """Back to the results."""
        self.wumpus.pop_screen()
