"""`TrainingScreen`: the round's stages, a progress bar and the loss as it falls; cancel.

The work runs in the App's worker (it outlives this screen); the App hands this screen each
progress message, so the screen only draws.
"""

from __future__ import annotations

import contextlib
from collections.abc import Sequence
from typing import ClassVar

from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Vertical
from textual.css.query import NoMatches
from textual.widgets import Footer, ProgressBar, Sparkline, Static

from engine.stages import RoundProgress, Stage
from wumpus_tui.plain import plain_line
from wumpus_tui.screens.base import WumpusScreen

STAGES: tuple[tuple[Stage, str], ...] = (
    (Stage.SAMPLE, "Choosing the training games"),
    (Stage.TRAIN, "Learning what you rewarded"),
    (Stage.EVALUATE, "Testing the agent in {games} games"),
    (Stage.ATTRIBUTE, "Measuring what matters to it"),
    (Stage.EXPLAIN, "Writing the explanation"),
)
"""The pipeline's stages as the screen lists them (`{games}`: the session's own number)."""


LOSS_LABEL = "Loss (lower: closer to your games)"
"""The learner's loss in words a demonstrator can follow, and its name for researchers."""


class TrainingScreen(WumpusScreen[None]):
    """Round k is training; keys: c cancel (asks first), Enter train again after a cancel."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("c", "cancel", "Cancel training"),
        Binding("enter", "retry", "Train again", key_display="⏎"),
    ]

    def __init__(self, round_index: int) -> None:
        super().__init__()
        self.round_index = round_index
        self.current_stage: Stage | None = None
        self.done: list[Stage] = []
        self.stopped = False

    def compose(self) -> ComposeResult:
        """Heading, stage list, bar, loss line and sparkline, status line."""
        with Vertical(id="training"):
            yield Static(self._heading(), id="training-heading", classes="heading")
            yield Static(id="stages")
            yield ProgressBar(total=1.0, show_eta=False, id="bar")
            yield Static(f"{LOSS_LABEL}: —", id="loss")
            yield Sparkline([], id="loss-curve")
            yield Static(id="training-status")
            if self._sends_data_away():
                yield Static(
                    "The explainer sends this round's numbers to an online service.",
                    classes="warning-line",
                )
        yield Footer(compact=True)

    def _heading(self) -> str:
        """What the screen is about: learning, or stopped."""
        if self.stopped:
            return f"Round {self.round_index}: training stopped"
        return f"Round {self.round_index}: the agent is learning"

    def show_stopping(self) -> None:
        """Cancel was asked for: the worker stops at its next check, within a moment."""
        with contextlib.suppress(NoMatches):
            self.query_one("#training-status", Static).update(
                "Stopping after the current step... Your demonstrations are saved."
            )

    def _sends_data_away(self) -> bool:
        """Whether the round about to run uses an online explainer (the session's choice)."""
        from wumpus_tui.pipeline import round_sends_data_away

        session = self.wumpus.session
        return session is not None and round_sends_data_away(
            session, self.wumpus.explainer_settings
        )

    def on_mount(self) -> None:
        """Draw the stages and any progress already received."""
        self._draw_stages()
        self.query_one("#training-status", Static).update(
            "Your demonstrations are saved. This takes a minute or so."
        )
        if self.wumpus.latest_progress is not None:
            self.show_progress(*self.wumpus.latest_progress)

    def _games(self) -> str:
        """The evaluation's games as the session asks for them, written out (1,000,000)."""
        session = self.wumpus.session
        return f"{session.loop.episodes:,}" if session is not None else "the test"

    def _draw_stages(self) -> None:
        lines = []
        for key, label in STAGES:
            if key is Stage.SAMPLE and self.round_index == 0:
                continue
            if key in self.done:
                mark = "✓"
            elif key == self.current_stage and not self.stopped:
                mark = "▶"
            else:
                mark = "·"
            lines.append(f" {mark} {label.format(games=self._games())}")
        self.query_one("#stages", Static).update("\n".join(lines))

    def show_progress(self, info: RoundProgress, losses: Sequence[float]) -> None:
        """Called by the App for each progress message (on the event loop)."""
        if not self.is_mounted:
            return
        with contextlib.suppress(NoMatches):  # a late message while the app shuts down
            self._show_progress(info, losses)

    def _show_progress(self, info: RoundProgress, losses: Sequence[float]) -> None:
        key = info.stage
        if key != self.current_stage and self.current_stage and self.current_stage not in self.done:
            self.done.append(self.current_stage)
        self.current_stage = key
        if info.fraction >= 1.0 and key not in self.done:
            self.done.append(key)
        self.stopped = False
        self._draw_stages()
        # The bar shows the whole round (it would restart at every stage otherwise).
        done = max(0.0, min(1.0, info.overall))
        self.query_one(ProgressBar).update(total=1.0, progress=done)
        if losses:
            self.query_one(Sparkline).data = list(losses)
            trend = ""
            if len(losses) > 1:
                trend = " (falling)" if losses[-1] < losses[0] else " (not falling yet)"
            self.query_one("#loss", Static).update(f"{LOSS_LABEL}: {losses[-1]:.3f}{trend}")
        if info.message:
            # Issue 12: the message may name the model ("llama [/x]"): plain text, not markup.
            self.query_one("#training-status", Static).update(plain_line(info.message))

    def show_cancelled(self, failed: bool = False) -> None:
        """Training stopped: say what is kept and how to go on."""
        self.stopped = True
        if self.is_mounted:
            self._draw_stages()
            self.query_one("#training-heading", Static).update(self._heading())
            word = "stopped with an error" if failed else "was cancelled"
            self.query_one("#training-status", Static).update(
                f"Training {word}. Your demonstrations are saved.\n"
                "Press Enter to train again, or q to save and quit."
            )
        self.refresh_bindings()

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        """Cancel while running; Train again only once stopped."""
        running = self.wumpus.round_running
        if action == "cancel":
            return running
        if action == "retry":
            return not running
        return True

    def action_cancel(self) -> None:
        """Ask whether to cancel (the same question as ctrl+c)."""
        self.wumpus.action_interrupt()

    def action_retry(self) -> None:
        """Start the round's pipeline again (finished stages are skipped by the pipeline)."""
        self.stopped = False
        self.wumpus.start_round()
        self.query_one("#training-heading", Static).update(self._heading())
        self.query_one("#training-status", Static).update("Training again...")
        self.refresh_bindings()
