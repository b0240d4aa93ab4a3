"""Pilot tests of the training screen: the "data leaves the machine" notice follows the
session's explainer, and a failed round shows plain words while its traceback goes to a log."""

from __future__ import annotations

import stat
import threading
from pathlib import Path
from typing import Any

import pytest

from engine.explanation import ExplainerSettings
from engine.session import SessionStore
from tests.tui.conftest import build_app, wait_until
from tests.tui.fakes import FIXED_TIME, add_demonstrations, fake_round_runner
from wumpus_tui.screens.error import ErrorScreen
from wumpus_tui.screens.training import TrainingScreen

SECRET = "sk-test-SECRET-123456789"


def ready_to_train(folder: Path, explainer: str, condition: str = "explained") -> None:
    """Save a session with all 15 demonstrations given, so opening it trains round 0."""
    store = SessionStore(folder)
    session = store.new_session("Alice", explainer=explainer, condition=condition)
    session = session.changed(created_at=FIXED_TIME)
    store.save(add_demonstrations(session, 15, 0))


async def notice_shown(folder: Path, environment: dict[str, str]) -> bool:
    """Open the session on the training screen; whether it says data leaves the machine."""
    settings = ExplainerSettings.from_env(environment)
    gate = threading.Event()  # hold the round while the screen is read
    app = build_app(folder, explainer_settings=settings, round_runner=fake_round_runner(gate=gate))
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")
        assert isinstance(app.screen, TrainingScreen)
        shown = bool(app.screen.query(".warning-line"))
    gate.set()  # leaving cancelled the held round; let its thread end
    return shown


async def test_a_gemini_session_says_so_when_the_environment_is_offline(
    sessions_dir: Path,
) -> None:
    ready_to_train(sessions_dir, "gemini")
    assert await notice_shown(sessions_dir, {})


async def test_an_offline_session_says_nothing_under_a_gemini_environment(
    sessions_dir: Path,
) -> None:
    ready_to_train(sessions_dir, "offline")
    assert not await notice_shown(sessions_dir, {"WUMPUS_TUI_EXPLAINER": "gemini"})


async def test_no_notice_when_the_condition_runs_no_explainer(sessions_dir: Path) -> None:
    ready_to_train(sessions_dir, "gemini", condition="shap-only")
    assert not await notice_shown(sessions_dir, {"WUMPUS_TUI_EXPLAINER": "gemini"})


def failing_runner(**_: Any) -> Any:
    """A round pipeline that fails with an error whose text carries the API key."""
    import os

    raise RuntimeError(f"the service refused the key {os.environ['GEMINI_API_KEY']}")


def screen_text(screen: Any) -> str:
    """Every Static's text on `screen`."""
    return "\n".join(str(widget.render()) for widget in screen.query("Static"))


async def test_a_failed_round_logs_the_traceback_not_the_screen(
    sessions_dir: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("GEMINI_API_KEY", SECRET)
    ready_to_train(sessions_dir, "offline")
    app = build_app(sessions_dir, round_runner=lambda session, **kw: failing_runner(**kw))
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")
        await wait_until(pilot, lambda: isinstance(app.screen, ErrorScreen))
        text = screen_text(app.screen)
        assert "Traceback" not in text and SECRET not in text
        assert "wumpus-tui.log" in text
        assert app.screen.details == ""
    logs = sessions_dir / ".logs"
    log = logs / "wumpus-tui.log"
    content = log.read_text()
    assert "Traceback" in content and "RuntimeError" in content
    assert SECRET not in content and "[redacted]" in content
    assert stat.S_IMODE(logs.stat().st_mode) == 0o700
    assert stat.S_IMODE(log.stat().st_mode) == 0o600
    assert [entry.id for entry in SessionStore(sessions_dir).list()]  # the log is not listed


async def test_the_bar_shows_the_whole_round_not_each_stage(sessions_dir: Path) -> None:
    """The bar must not restart at every stage: it follows the round's overall share."""
    from textual.widgets import ProgressBar

    from engine.stages import RoundProgress, Stage

    ready_to_train(sessions_dir, "offline")
    gate = threading.Event()
    app = build_app(sessions_dir, round_runner=fake_round_runner(gate=gate))
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")
        screen = app.screen
        assert isinstance(screen, TrainingScreen)
        evaluating = RoundProgress(Stage.EVALUATE, 0.0, "Testing")
        screen.show_progress(evaluating, [])
        assert screen.query_one(ProgressBar).progress == pytest.approx(evaluating.overall)
        assert evaluating.overall == pytest.approx(0.8)  # sampling and training are done
        training = RoundProgress(Stage.TRAIN, 0.5, "Learning")
        screen.show_progress(training, [])  # half the stage, not half the bar
        assert screen.query_one(ProgressBar).progress == pytest.approx(training.overall)
        assert training.overall != pytest.approx(0.5)
    gate.set()


QUOTED_SECRET = 'sk-Mixed"Case\\Key-123456789'
"""A key with a quote and a backslash: its JSON-escaped form differs from the plain text, so
only the plain-text redaction (`redact_plain`) can take it out of a log."""


async def test_the_log_is_redacted_in_any_letter_case(
    sessions_dir: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("GEMINI_API_KEY", QUOTED_SECRET)

    def echoing_runner(session: Any, **_: Any) -> Any:
        raise RuntimeError(
            f"refused {QUOTED_SECRET.lower()} / {QUOTED_SECRET.upper()} / "
            f"{QUOTED_SECRET.swapcase()} / {QUOTED_SECRET}"
        )

    ready_to_train(sessions_dir, "offline")
    app = build_app(sessions_dir, round_runner=echoing_runner)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")
        await wait_until(pilot, lambda: isinstance(app.screen, ErrorScreen))
    content = (sessions_dir / ".logs" / "wumpus-tui.log").read_text()
    assert "refused" in content
    assert QUOTED_SECRET.lower() not in content.lower()
    assert content.count("[redacted]") >= 4


async def test_a_stage_the_disk_cannot_hold_stops_the_round_in_plain_words(
    sessions_dir: Path,
) -> None:
    """The App saves each stage the worker yields; a full disk stops the round, says so, and
    leaves the file as it was (the worker itself never writes)."""
    from tests.tui.fakes import FullDisk

    ready_to_train(sessions_dir, "offline")
    storage = FullDisk()
    store = SessionStore(sessions_dir, storage=storage)
    gate = threading.Event()
    app = build_app(sessions_dir, store=store, round_runner=fake_round_runner(gate=gate))
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")
        training = app.screen
        assert isinstance(training, TrainingScreen)
        await wait_until(pilot, lambda: app.latest_progress is not None)
        storage.full = True
        gate.set()  # the round yields its filled session: the App's save fails
        await wait_until(pilot, lambda: isinstance(app.screen, ErrorScreen))
        # The dialog is on the stack before it is composed: wait for its words.
        await wait_until(pilot, lambda: "disk is full" in screen_text(app.screen))
        await wait_until(pilot, lambda: not app.round_running)
        assert training.stopped
    [entry] = SessionStore(sessions_dir).list()
    assert SessionStore(sessions_dir).load(entry.id).rounds == []
