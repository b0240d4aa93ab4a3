"""The grid's legend breaks lines between items only, at every size (at 60x20 it once read
"G goal  S" over "start")."""

from __future__ import annotations

from pathlib import Path

import pytest
from textual.geometry import Region

from tests.tui.conftest import build_app
from wumpus_tui.game_words import LEGEND
from wumpus_tui.widgets.legend import legend_lines


def test_lines_break_between_items() -> None:
    assert legend_lines(["A you", "M monster", "H hole"], 16) == ["A you  M monster", "H hole"]
    assert legend_lines(["a long item"], 4) == ["a long item"]  # alone on its line, uncut
    for width in range(8, 60):
        for line in legend_lines(LEGEND, width):
            assert line.split("  ") and all(part in LEGEND for part in line.split("  "))


@pytest.mark.parametrize("size", [(60, 20), (80, 24), (120, 40)])
async def test_the_drawn_legend_splits_no_item(sessions_dir: Path, size: tuple[int, int]) -> None:
    app = build_app(sessions_dir)
    async with app.run_test(size=size) as pilot:
        await pilot.press("n", "enter")
        legend = app.screen.query_one("#legend")
        lines = legend.render_lines(Region(0, 0, legend.size.width, legend.size.height))
        drawn = [strip.text.strip() for strip in lines if strip.text.strip()]
        assert drawn and all(part in LEGEND for line in drawn for part in line.split("  "))
        assert sorted(part for line in drawn for part in line.split("  ")) == sorted(LEGEND)
