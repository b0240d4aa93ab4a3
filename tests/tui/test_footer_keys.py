"""Every key a screen offers in its footer is drawn whole, at 80x24 and at 60x20, on every
screen and in every state of the game screen (the footer was cut after a game: "? He",
"q Sa"). A test walks the screens; `test_layout_fits` checks the boxes, this the keys."""

from __future__ import annotations

import threading
from collections.abc import Sequence
from pathlib import Path

import pytest

from tests.tui.conftest import build_app, play_one, saved_session, wait_until
from tests.tui.fakes import fake_round_runner

PLAY = "play a game"

WALKS: dict[str, tuple[dict[str, int], Sequence[str], set[str]]] = {
    # name: (the saved session, the keys, the footer keys needed to go on and to quit)
    "home": ({"demonstrations": 3}, (), {"New session", "Save & quit"}),
    "new session form": ({}, ("n",), {"Start", "Back"}),
    "game under way": ({}, ("n", "enter", "down"), {"Move", "Save & quit"}),
    "a game just ended": ({"demonstrations": 3}, ("enter", PLAY), {"Next game", "Save & quit"}),
    "the round's last game": ({"demonstrations": 14}, ("enter", PLAY), {"Teach agent"}),
    "a game left out": ({"demonstrations": 3}, ("enter", PLAY, "x"), {"Take back", "Next game"}),
    "ending question": ({}, ("n", "enter", "down", "right"), {"Move", "Save & quit"}),
    "training": ({"demonstrations": 15}, ("enter",), {"Save & quit"}),
    "results": ({"rounds": 1}, ("enter",), {"Correct", "Finish", "Save & quit"}),
    "results, side panel": ({"rounds": 1}, ("enter", "tab"), {"Correct", "Save & quit"}),
    "games": ({"rounds": 1}, ("enter", "g"), {"Back", "Save & quit"}),
    "replay": ({"rounds": 1}, ("enter", "w"), {"Back", "Save & quit"}),
    "rating": ({"rounds": 1}, ("enter", "c"), {"Rate"}),
    "corrective game": ({"rounds": 1}, ("enter", "c", "5"), {"Move", "Save & quit"}),
    "interview": ({"rounds": 1}, ("enter", "f", "6"), {"Save answers", "Save & quit"}),
    "help": ({"rounds": 1}, ("enter", "question_mark"), {"Close help"}),
    "leave question": ({}, ("n", "enter", "escape"), {"Yes", "No"}),
}


@pytest.mark.parametrize("size", [(80, 24), (60, 20)], ids=["80x24", "60x20"])
@pytest.mark.parametrize("walk", list(WALKS))
async def test_every_footer_key_is_drawn_whole(
    sessions_dir: Path, walk: str, size: tuple[int, int]
) -> None:
    shape, keys, needed = WALKS[walk]
    if shape:
        saved_session(sessions_dir, **shape)
    gate = threading.Event()  # training holds (never set), so its screen stays
    app = build_app(sessions_dir, round_runner=fake_round_runner(gate=gate, hold_at=3))
    async with app.run_test(size=size) as pilot:
        for key in keys:
            await (play_one(pilot, app) if key == PLAY else pilot.press(key))
        if walk == "training":
            await wait_until(pilot, lambda: app.latest_progress is not None)
        await pilot.pause()
        shown = [key for key in app.screen.query("FooterKey") if key.display]
        drawn = {key.description for key in shown}
        assert needed <= drawn, f"{walk}: {sorted(needed - drawn)} not in the footer"
        width = size[0]
        cut = [
            key.description for key in shown if not 0 <= key.region.x < key.region.right <= width
        ]
        assert cut == [], f"{walk} at {size}: cut off {cut}"
        gate.set()
