"""From 60x20 (the smallest size the app supports) to 120x40, no widget on any screen spills
off the side, the footer's keys all show, and a large terminal gives the grid more room.

Why a rule rather than more snapshots: a box one column too wide loses its right border and
the last letter of its labels, which a snapshot records as "expected" once it is accepted.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import pytest
from textual.screen import Screen
from textual.widget import Widget

from tests.tui.conftest import build_app, saved_session

SIZES = ((60, 20), (80, 24), (120, 40))

WALKS: dict[str, tuple[dict[str, int], Sequence[str]]] = {
    "home": ({"demonstrations": 3}, ()),
    "new session form": ({}, ("n",)),
    "demonstration": ({}, ("n", "enter")),
    "results": ({"rounds": 1}, ("enter",)),
    "results, side panel": ({"rounds": 1}, ("enter", "tab")),
    "games": ({"rounds": 1}, ("enter", "g")),
    "replay": ({"rounds": 1}, ("enter", "w")),
    "rating": ({"rounds": 1}, ("enter", "c")),
    "corrective demonstration": ({"rounds": 1}, ("enter", "c", "5")),
    "interview": ({"rounds": 1}, ("enter", "f", "6")),
    "help": ({"rounds": 1}, ("enter", "question_mark")),
}


def _scrolled(widget: Widget) -> bool:
    """Inside a box that scrolls up and down (what is below is reached by scrolling)."""
    return any(
        isinstance(node, Widget)
        and not isinstance(node, Screen)
        and node.styles.overflow_y in ("auto", "scroll")
        for node in widget.ancestors
    )


def _spilling(widgets: Sequence[Widget], width: int, height: int) -> list[str]:
    """Visible widgets whose box ends right of the screen, or below it where nothing
    scrolls, with their boxes."""
    return [
        f"{widget!r} at {widget.region}"
        for widget in widgets
        if widget.display
        and widget.region.width
        and (
            widget.region.right > width or (widget.region.bottom > height and not _scrolled(widget))
        )
    ]


@pytest.mark.parametrize("size", SIZES, ids=[f"{w}x{h}" for w, h in SIZES])
@pytest.mark.parametrize("screen_name", list(WALKS))
async def test_nothing_spills_off_the_screen(
    sessions_dir: Path, screen_name: str, size: tuple[int, int]
) -> None:
    session_shape, keys = WALKS[screen_name]
    if session_shape:
        saved_session(sessions_dir, **session_shape)
    app = build_app(sessions_dir)
    async with app.run_test(size=size) as pilot:
        await pilot.press(*keys)
        await pilot.pause()
        widgets = list(app.screen.query("*"))
        assert len(widgets) > 3, f"{screen_name}: the screen did not open"
        assert _spilling(widgets, *size) == []
        footer_keys = [w for w in widgets if type(w).__name__ == "FooterKey" and w.display]
        assert all(key.region.width for key in footer_keys), "a footer key has no room"


async def test_at_60x20_the_results_give_each_column_the_full_width(sessions_dir: Path) -> None:
    saved_session(sessions_dir, rounds=2)
    app = build_app(sessions_dir)
    async with app.run_test(size=(60, 20)) as pilot:
        await pilot.press("enter")
        box = app.screen.query_one("#explanation-box")
        assert box.region.width >= 56  # was 18 characters beside the side panel
        assert not app.screen.query_one("#results-side").display
        await pilot.press("tab")
        side = app.screen.query_one("#results-side")
        assert side.display and side.region.width >= 56 and not box.display
        history = app.screen.query_one("#history")
        side.scroll_to_widget(history, animate=False)
        await pilot.pause()
        assert history.region.height >= 4  # the rounds table is on screen, all rows
        assert "Tab: back to the explanation" in str(app.screen.query_one("#panel-hint").render())
        await pilot.press("tab")
        assert box.display and app.screen.focused is box


async def test_at_60x20_the_game_panel_is_whole(sessions_dir: Path) -> None:
    app = build_app(sessions_dir)
    async with app.run_test(size=(60, 20)) as pilot:
        await pilot.press("n", "enter")
        goal = app.screen.query_one("#demo-goal")
        footer = app.screen.query_one("Footer")
        assert goal.region.bottom <= footer.region.y  # the rules are not cut off
        assert goal.region.right <= 60


async def test_a_large_terminal_draws_a_larger_grid(sessions_dir: Path) -> None:
    widths = {}
    for size in SIZES:
        app = build_app(sessions_dir)
        async with app.run_test(size=size) as pilot:
            await pilot.press("n", "enter")
            widths[size] = app.screen.query_one("WorldGrid").region.size
            await pilot.press("escape", "y")
    small, normal, large = (widths[size] for size in SIZES)
    assert small.width < normal.width < large.width
    assert small.height < normal.height < large.height
    assert large.height + 4 <= 40  # heading, border and footer still fit


async def test_the_grid_follows_a_resize(sessions_dir: Path) -> None:
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("n", "enter")
        before = app.screen.query_one("WorldGrid").region.width
        await pilot.resize_terminal(120, 40)
        await pilot.pause()
        assert app.screen.query_one("WorldGrid").region.width > before
