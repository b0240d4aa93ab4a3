"""After a game ends its board stays until Space: typed-ahead moves never start the next game."""

from __future__ import annotations

from pathlib import Path

from tests.tui.conftest import PATH_KEYS, build_app, play_one
from wumpus_tui.screens.demonstration import DemonstrationScreen


async def test_moves_after_a_game_wait_for_space(sessions_dir: Path) -> None:
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("n", "enter")  # a new session with the defaults
        screen = app.screen
        assert isinstance(screen, DemonstrationScreen)
        await play_one(pilot, app)
        assert screen.game_over
        assert len(app.session.demonstrations) == 1
        await pilot.press(*PATH_KEYS)  # typed ahead: ignored, nothing moves or is saved
        assert screen.game_over and screen.episode.steps
        assert len(app.session.demonstrations) == 1
        assert "Press Space for the next game" in str(screen.query_one("#demo-last").render())
        await pilot.press("r")  # restart does nothing to a finished game
        assert screen.game_over
        await pilot.press("space")
        assert not screen.game_over and not screen.episode.steps
        assert "Game 2 · 1 of 15 counted" in str(screen.query_one("#demo-heading").render())
        await pilot.press("j")
        assert len(screen.episode.steps) == 1
