"""The home screen lists every file of the sessions folder, unreadable ones with the reason."""

from __future__ import annotations

from pathlib import Path

from textual.widgets import OptionList

from tests.tui.conftest import build_app, saved_session
from wumpus_tui.screens.demonstration import DemonstrationScreen


async def test_several_unreadable_files_are_listed_and_the_rest_still_opens(
    sessions_dir: Path,
) -> None:
    good = saved_session(sessions_dir, "Alice", demonstrations=3)
    (sessions_dir / "empty.json").write_bytes(b"")
    (sessions_dir / "array.json").write_bytes(b"[1, 2]")
    text = (sessions_dir / f"{good.id}.json").read_bytes()
    (sessions_dir / "truncated.json").write_bytes(text[:700])
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        listing = app.screen.query_one("#sessions", OptionList)
        prompts = [str(listing.get_option_at_index(i).prompt) for i in range(listing.option_count)]
        assert len(prompts) == 4, prompts
        bad = [p for p in prompts if "cannot be read" in p]
        assert sorted(p.split(" — ")[0].strip(" ›") for p in bad) == [
            "array.json",
            "empty.json",
            "truncated.json",
        ]
        assert any("empty" in p for p in bad) and any("array" in p for p in bad)
        await pilot.press("enter")  # the one readable session, highlighted first
        assert isinstance(app.screen, DemonstrationScreen)
        assert app.session is not None and app.session.id == good.id
