"""Messages a person must not miss stay until read, and keys that did nothing say so
(issue 13): the interview's "saved, thank you", a cancel that came too late, Ctrl+C at home,
the line after quitting a finished session."""

from __future__ import annotations

import threading
from pathlib import Path

from tests.tui.conftest import build_app, saved_session, wait_until
from tests.tui.fakes import fake_round_runner
from wumpus_tui.screens.confirm import ConfirmScreen
from wumpus_tui.screens.home import HomeScreen
from wumpus_tui.screens.notice import NoticeScreen
from wumpus_tui.screens.results import ResultsScreen
from wumpus_tui.screens.training import TrainingScreen


async def test_save_answers_says_saved_thank_you_until_read(
    sessions_dir: Path,
) -> None:
    saved_session(sessions_dir, rounds=1)
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter", "f", "6", *"yes")
        await pilot.press(*["enter"] * 6)  # through every question, to "Save answers"
        assert app.session.interview is None  # the last question's Enter saves nothing
        await pilot.press("enter")  # Enter on "Save answers" saves
        assert isinstance(app.screen, NoticeScreen)
        assert app.screen.title_text == "Saved, thank you"
        assert "answers are saved" in app.screen.message
        await pilot.pause(0.5)
        assert isinstance(app.screen, NoticeScreen)  # not a toast: it stays
        assert app.session.interview.completed_at is not None
        await pilot.press("enter")
        assert isinstance(app.screen, ResultsScreen) and app.screen.finished


async def test_a_cancel_confirmed_after_the_round_finished_says_so_until_read(
    sessions_dir: Path,
) -> None:
    saved_session(sessions_dir, demonstrations=15)
    gate = threading.Event()
    app = build_app(sessions_dir, round_runner=fake_round_runner(gate=gate))
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")
        assert isinstance(app.screen, TrainingScreen)
        await wait_until(pilot, lambda: app.latest_progress is not None)
        await pilot.press("c")
        assert isinstance(app.screen, ConfirmScreen)
        gate.set()  # the round finishes while the question is open
        await wait_until(pilot, lambda: isinstance(app.screen, NoticeScreen))
        assert app.screen.title_text == "Training had already finished"
        await pilot.press("y")  # the late answer changes nothing
        assert isinstance(app.screen, NoticeScreen)
        await pilot.press("enter")
        assert isinstance(app.screen, ResultsScreen)


async def test_ctrl_c_on_home_says_there_is_nothing_to_cancel(sessions_dir: Path) -> None:
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("ctrl+c")
        assert isinstance(app.screen, HomeScreen) and app.is_running
        (notice,) = app._notifications  # the toast's text is what we check
        assert "nothing to cancel" in notice.message and "press q" in notice.message


async def test_quitting_a_finished_session_does_not_ask_to_go_on(sessions_dir: Path) -> None:
    saved_session(sessions_dir, rounds=1)
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter", "f", "6", *["enter"] * 7, "enter")  # 7th: Save answers
        assert isinstance(app.screen, ResultsScreen)
        await pilot.press("q")
    assert app.farewell is not None
    assert "go on where you stopped" not in app.farewell
    assert "Finished after 1 round" in app.farewell and "read its results again" in app.farewell


async def test_the_watch_speed_is_remembered(sessions_dir: Path) -> None:
    from wumpus_tui.screens.replay import SPEEDS, ReplayScreen

    saved_session(sessions_dir, rounds=1)
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter", "w")
        assert isinstance(app.screen, ReplayScreen)
        start = app.screen.speed_index
        await pilot.press("plus", "plus")
        assert app.screen.speed_index == start + 2
        await pilot.press("q")  # saves and releases the session
    again = build_app(sessions_dir)
    async with again.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter", "w")
        assert SPEEDS[again.screen.speed_index] == SPEEDS[start + 2]
        assert f"Speed: {SPEEDS[start + 2]:g}" in str(
            again.screen.query_one("#replay-speed").render()
        )
