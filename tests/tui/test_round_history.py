"""The rounds table: a timed-out column (issue 11), and it fits the side panel at 80x24."""

from __future__ import annotations

from pathlib import Path

from rich.console import Console

from tests.tui.conftest import saved_session
from wumpus_tui.widgets.round_history import history_table


def test_the_table_has_a_timed_out_column_and_fits_39_columns(sessions_dir: Path) -> None:
    session = saved_session(sessions_dir, rounds=3).with_round_changes(1, rating=7)
    console = Console(width=39, record=True, color_system=None)
    console.print(history_table(session.rounds))
    lines = console.export_text().splitlines()
    assert lines[0].split() == ["timed"] and lines[1].split()[-2:] == ["out", "rated"]
    assert "…" not in "".join(lines)  # nothing cut short
    rates = [session.rounds[i].evaluation.timeout_rate for i in range(3)]
    assert [row.split()[5] for row in lines[2:5]] == [f"{rate:.0%}" for rate in rates]
