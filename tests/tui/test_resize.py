"""Every layout decision follows the current size: 60x20 → 80x24 → 60x20 gives each size its
own layout back (after a resize back to 80x24 the rules and scoring lines once stayed
missing for the rest of the session)."""

from __future__ import annotations

from pathlib import Path

from tests.tui.conftest import build_app, play_one, saved_session


def _game_layout(app) -> tuple[bool, int, int, bool]:
    """Whether the rules show, the grid's width, the legend's rows, the -small mark."""
    screen = app.screen
    return (
        screen.query_one("#demo-goal").display,
        screen.query_one("WorldGrid").region.width,
        screen.query_one("#legend").region.height,
        app.has_class("-small"),
    )


async def test_the_game_screen_follows_each_resize(sessions_dir: Path) -> None:
    saved_session(sessions_dir, demonstrations=3)  # played: at 60x20 the rules go to help
    app = build_app(sessions_dir)
    async with app.run_test(size=(60, 20)) as pilot:
        await pilot.press("enter")
        await play_one(pilot, app)  # a finished board on screen too
        small = _game_layout(app)
        assert small[0] is False and small[3] is True
        await pilot.resize_terminal(80, 24)
        await pilot.pause()
        normal = _game_layout(app)
        assert normal[0] is True and normal[3] is False  # the rules and scoring are back
        assert normal[1] > small[1] and normal[2] < small[2]  # a larger grid, a wider legend
        goal = app.screen.query_one("#demo-goal")
        assert "Score: +50 the goal" in str(goal.render())
        assert goal.region.bottom <= app.screen.query_one("Footer").region.y  # all of it shows
        await pilot.resize_terminal(60, 20)
        await pilot.pause()
        assert _game_layout(app) == small
        await pilot.press("space")  # the next game, still at 60x20, then 80x24 again
        await pilot.resize_terminal(80, 24)
        await pilot.pause()
        assert _game_layout(app)[:2] == normal[:2]


async def test_the_results_screen_follows_each_resize(sessions_dir: Path) -> None:
    saved_session(sessions_dir, rounds=1)
    app = build_app(sessions_dir)
    async with app.run_test(size=(60, 20)) as pilot:
        await pilot.press("enter")
        side = app.screen.query_one("#results-side")
        assert not side.display  # one column at a time
        await pilot.resize_terminal(80, 24)
        await pilot.pause()
        assert side.display and app.screen.query_one("#explanation-box").display
        await pilot.resize_terminal(60, 20)
        await pilot.pause()
        assert not side.display
