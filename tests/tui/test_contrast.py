"""High contrast (F2) recolours the grid itself, not only the frame around it."""

from __future__ import annotations

from pathlib import Path

from tests.tui.conftest import build_app


async def test_high_contrast_recolours_every_kind_of_cell(sessions_dir: Path) -> None:
    from rich.color import Color

    from wumpus_tui.widgets.world_grid import WorldGrid

    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("n", "enter")
        grid = app.screen.query_one(WorldGrid)
        kinds = ("ice", "track", "hole", "goal", "agent", "monster", "both")

        def colours() -> dict[str, tuple[Color | None, Color | None]]:
            styles = {k: grid.get_component_rich_style(f"world-grid--{k}") for k in kinds}
            return {k: (s.bgcolor, s.color) for k, s in styles.items()}

        before = colours()
        await pilot.press("f2")
        await pilot.pause()
        after = colours()
        assert all(before[k] != after[k] for k in kinds), (before, after)
        assert after["ice"] == (Color.parse("#000000"), Color.parse("#ffffff"))
        assert len(set(after.values())) == len(kinds)  # every kind tells apart
        assert any("High contrast on" in n.message for n in app._notifications)
