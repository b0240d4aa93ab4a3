"""`RoundHistory`: every round's results side by side, so progress across rounds is visible."""

from __future__ import annotations

from collections.abc import Sequence

from rich.table import Table
from textual.widgets import Static

from engine.session import RoundRecord


def history_table(rounds: Sequence[RoundRecord]) -> Table:
    """Round, win rate, mean return, eaten, hole and out-of-moves rates, the user's rating.

    "timed out" (out of moves: a game that ran to the step limit) has its own column: an agent
    that stands still loses that way, and the other columns would not show it (issue 11).
    """
    # One space between columns: seven columns fit the side panel's 39 at 80x24.
    table = Table(box=None, header_style="bold", pad_edge=False, padding=(0, 1, 0, 0))
    for name in ("round", "won", "score", "eaten", "hole", "timed\nout", "rated"):
        table.add_column(name, justify="right")
    for record in rounds:
        ev = record.evaluation
        if ev is None:
            table.add_row(str(record.index), "—", "—", "—", "—", "—", "—")
            continue
        table.add_row(
            str(record.index),
            f"{ev.win_rate:.0%}",
            f"{ev.mean_return:.1f}",
            f"{ev.eaten_rate:.0%}",
            f"{ev.hole_rate:.0%}",
            f"{ev.timeout_rate:.0%}",
            f"{record.rating}/7" if record.rating else "—",
        )
    return table


class RoundHistory(Static):
    """The table of all rounds so far."""

    def __init__(self, rounds: Sequence[RoundRecord], *, id: str | None = None) -> None:
        super().__init__(id=id)
        self.rounds = tuple(rounds)

    def on_mount(self) -> None:
        """Draw the table."""
        self.update(history_table(self.rounds))
