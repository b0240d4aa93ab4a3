"""Pilot tests of leaving the app: typed answers are kept, a failed save asks before quitting,
SIGHUP reports a failed save, and a round's thread never writes after the lock is released."""

from __future__ import annotations

import os
import signal
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from engine.session import SessionLock, SessionLockedError, SessionStore, session_status
from tests.tui.conftest import build_app, saved_session, wait_until
from tests.tui.fakes import FullDisk, fill_round
from wumpus_tui.messages import ProgressInfo
from wumpus_tui.screens.confirm import ConfirmScreen
from wumpus_tui.screens.interview import InterviewScreen
from wumpus_tui.screens.training import TrainingScreen


def on_disk(folder: Path):
    """The one session of the folder, read back from its file."""
    [entry] = SessionStore(folder).list()
    return SessionStore(folder).load(entry.id)


async def to_interview(pilot: Any) -> None:
    """Resume a session with one finished round, finish it (rated 6): the closing questions."""
    await pilot.press("enter", "f", "6")
    assert isinstance(pilot.app.screen, InterviewScreen)


async def test_ctrl_q_keeps_typed_interview_answers(sessions_dir: Path) -> None:
    saved_session(sessions_dir, rounds=1)
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await to_interview(pilot)
        await pilot.press(*"yes", "enter", *"a bit")  # two answers, not saved with ctrl+s
        await pilot.press("ctrl+q")
    assert app.return_code == 0
    interview = on_disk(sessions_dir).interview
    assert interview.answers == {"understood": "yes", "helpful": "a bit"}
    assert interview.completed_at is None
    again = build_app(sessions_dir)
    async with again.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")  # resume: back at the questions, answers filled in
        assert isinstance(again.screen, InterviewScreen)
        assert again.screen.query_one("#answer-understood").value == "yes"
        await pilot.press(*", mostly")  # typing adds to the saved answer, never replaces it
        await pilot.press("ctrl+s")
    finished = on_disk(sessions_dir).interview
    assert finished.completed_at is not None
    assert finished.answers == {"understood": "yes, mostly", "helpful": "a bit"}


async def test_sighup_keeps_typed_interview_answers(sessions_dir: Path) -> None:
    saved_session(sessions_dir, rounds=1)
    app = build_app(sessions_dir, handle_signals=True)
    async with app.run_test(size=(80, 24)) as pilot:
        await to_interview(pilot)
        await pilot.press(*"yes")
        os.kill(os.getpid(), signal.SIGHUP)
        await wait_until(pilot, lambda: app._exit_renderables is not None or not app.is_running)
    assert app.return_code == 129  # 128 + SIGHUP: a dropped connection is not a clean exit
    assert on_disk(sessions_dir).interview.answers == {"understood": "yes"}


def full_disk_app(folder: Path, **options: Any) -> tuple[Any, FullDisk]:
    """An app whose store writes through a storage seam the test can fill up."""
    storage = FullDisk()
    return build_app(folder, store=SessionStore(folder, storage=storage), **options), storage


async def test_a_failed_save_asks_before_quitting_and_n_stays(sessions_dir: Path) -> None:
    saved_session(sessions_dir, rounds=1)
    app, storage = full_disk_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await to_interview(pilot)
        await pilot.press(*"yes")
        storage.full = True
        await pilot.press("ctrl+q")
        assert app.is_running and isinstance(app.screen, ConfirmScreen)
        assert "Quit without saving?" in app.screen.title_text
        assert "disk is full" in app.screen.message
        await pilot.press("n")  # stay
        assert app.is_running and isinstance(app.screen, InterviewScreen)
        storage.full = False  # space freed: quitting now saves
        await pilot.press("ctrl+q")
    assert app.return_code == 0
    assert on_disk(sessions_dir).interview.answers == {"understood": "yes"}


async def test_a_failed_save_then_y_quits_without_saving(sessions_dir: Path) -> None:
    saved_session(sessions_dir, rounds=1)
    app, storage = full_disk_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await to_interview(pilot)
        await pilot.press(*"yes")
        storage.full = True
        await pilot.press("ctrl+q")  # (q would be typed into the answer field)
        assert isinstance(app.screen, ConfirmScreen)
        await pilot.press("y")
    assert app.return_code == 1
    assert on_disk(sessions_dir).interview is None
    with SessionLock(sessions_dir / f"{on_disk(sessions_dir).id}.json"):
        pass  # the lock was released


async def test_sighup_with_a_failed_save_reports_it_and_exits(sessions_dir: Path, capfd) -> None:
    saved_session(sessions_dir, rounds=1)
    app, storage = full_disk_app(sessions_dir, handle_signals=True)
    async with app.run_test(size=(80, 24)) as pilot:
        await to_interview(pilot)
        await pilot.press(*"yes")
        storage.full = True
        os.kill(os.getpid(), signal.SIGHUP)
        await wait_until(pilot, lambda: app._exit_renderables is not None or not app.is_running)
    assert app.return_code == 1
    assert "could not be saved" in capfd.readouterr().err
    log = (sessions_dir / ".logs" / "wumpus-tui.log").read_text()
    assert "could not be saved at hangup" in log


def slow_saver(seconds: float | threading.Event, record: dict[str, Any]) -> Callable[..., Any]:
    """A round pipeline whose one stage takes `seconds` (or lasts until the event is set)
    without checking `should_stop`.

    It then saves the filled round and notes in `record` whether the session's lock was
    still held by the app at that moment, and whether the save was let through.
    """

    def run(session: Any, *, explainer_settings: Any, progress: Any, should_stop: Any, save: Any):
        copy = session.model_copy(deep=True)
        progress(ProgressInfo("train", 0.5, "Learning", 1.0))
        record["started"].set()
        # The stage's time counts from the moment the test lets it go (just before q), so
        # a slow machine cannot finish the round before the test has pressed anything.
        record["go"].wait(30)
        if isinstance(seconds, threading.Event):
            seconds.wait(30)
        else:
            time.sleep(seconds)
        copy = fill_round(copy, session_status(copy).round)
        path = record["folder"] / f"{copy.id}.json"
        try:
            with SessionLock(path):
                record["locked"] = False
        except SessionLockedError:
            record["locked"] = True
        try:
            save(copy)
        finally:
            record["finished"].set()
        return copy

    return run


def saver_record(folder: Path) -> dict[str, Any]:
    """What `slow_saver` reports to the test."""
    return {
        "folder": folder,
        "started": threading.Event(),
        "go": threading.Event(),
        "finished": threading.Event(),
    }


async def test_quit_waits_for_a_round_that_stops_soon(sessions_dir: Path) -> None:
    saved_session(sessions_dir, demonstrations=15)
    record = saver_record(sessions_dir)
    app = build_app(sessions_dir, round_runner=slow_saver(0.5, record))
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")  # resume: trains
        assert isinstance(app.screen, TrainingScreen)
        await wait_until(pilot, record["started"].is_set)
        record["go"].set()
        await pilot.press("q")
    assert record["finished"].wait(5)
    assert record["locked"], "the round saved after the lock was released"
    assert on_disk(sessions_dir).rounds[0].evaluation is not None  # its save was kept


async def test_a_round_still_saving_after_quit_is_shut_out(sessions_dir: Path) -> None:
    saved_session(sessions_dir, demonstrations=15)
    record = saver_record(sessions_dir)
    stage_done = threading.Event()  # the stage lasts until the test ends it: no clock
    app = build_app(sessions_dir, round_runner=slow_saver(stage_done, record))
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")
        await wait_until(pilot, record["started"].is_set)
        record["go"].set()
        await pilot.press("q")
        await wait_until(pilot, lambda: not app.is_running or app._exit_renderables is not None)
        # Quitting ended while the stage was still running: it did not wait for the stage.
        assert not record["finished"].is_set()
    stage_done.set()
    assert record["finished"].wait(30)
    assert not record["locked"]  # the lock was released before the thread tried to save...
    assert on_disk(sessions_dir).rounds == []  # ...so its save was dropped
