"""A stall is named when it happens: after 15 waits in a row the game screen says, once a
game, that a game left standing teaches the agent to stand still, and which keys end it or
leave it out (a game of 100 waits got no word until the explanation, after training)."""

from __future__ import annotations

from pathlib import Path

from tests.tui.conftest import build_app
from wumpus_tui.episode import STALL_WAITS


def _notice(app) -> str:
    stall = app.screen.query_one("#demo-stall")
    return str(stall.render()) if stall.display else ""


async def test_fifteen_waits_in_a_row_bring_the_notice_once(sessions_dir: Path) -> None:
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("n", "enter")
        await pilot.press(*["up"] * (STALL_WAITS - 1))  # into the top edge: a wait each
        assert _notice(app) == ""
        await pilot.press("up")
        text = _notice(app)
        assert "teaches the agent to stand still" in text
        assert "press r" in text and "out with x" in text  # the keys that end or leave it out
        notice = app.screen.query_one("#demo-stall")
        assert notice.region.bottom <= app.screen.query_one("Footer").region.y  # on screen
        await pilot.press("right", *["up"] * STALL_WAITS)  # moving on: it is not said again
        assert app.screen.stall_told and _notice(app) == text
        await pilot.press("r")  # a new game starts without it
        assert _notice(app) == "" and not app.screen.stall_told
        await pilot.press(*["up"] * STALL_WAITS)
        assert _notice(app) == text  # said again in the new game


async def test_the_notice_fits_at_60x20(sessions_dir: Path) -> None:
    app = build_app(sessions_dir)
    async with app.run_test(size=(60, 20)) as pilot:
        await pilot.press("n", "enter", *["up"] * STALL_WAITS)
        notice = app.screen.query_one("#demo-stall")
        assert notice.display and notice.region.bottom <= app.screen.query_one("Footer").region.y
