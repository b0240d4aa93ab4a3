"""At 80x24, the smallest size the app supports, no widget on any screen spills off the side.

Why a rule rather than more snapshots: a box one column too wide loses its right border and
the last letter of its labels, which a snapshot records as "expected" once it is accepted.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import pytest
from textual.widget import Widget

from tests.tui.conftest import build_app, saved_session

SIZE = (80, 24)

WALKS: dict[str, tuple[dict[str, int], Sequence[str]]] = {
    "home": ({"demonstrations": 3}, ()),
    "new session form": ({}, ("n",)),
    "demonstration": ({}, ("n", "enter")),
    "results": ({"rounds": 1}, ("enter",)),
    "replay": ({"rounds": 1}, ("enter", "w")),
    "rating": ({"rounds": 1}, ("enter", "c")),
    "corrective demonstration": ({"rounds": 1}, ("enter", "c", "5")),
    "interview": ({"rounds": 1}, ("enter", "f", "6")),
    "help": ({"rounds": 1}, ("enter", "question_mark")),
}


def _spilling(widgets: Sequence[Widget], width: int) -> list[str]:
    """Visible widgets whose box ends right of the screen, with their boxes."""
    return [
        f"{widget!r} at {widget.region}"
        for widget in widgets
        if widget.display and widget.region.width and widget.region.right > width
    ]


@pytest.mark.parametrize("screen_name", list(WALKS))
async def test_nothing_spills_off_an_80_column_screen(sessions_dir: Path, screen_name: str) -> None:
    session_shape, keys = WALKS[screen_name]
    if session_shape:
        saved_session(sessions_dir, **session_shape)
    app = build_app(sessions_dir)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press(*keys)
        await pilot.pause()
        widgets = list(app.screen.query("*"))
        assert len(widgets) > 3, f"{screen_name}: the screen did not open"
        assert _spilling(widgets, SIZE[0]) == []
