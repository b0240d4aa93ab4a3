"""Issue 7, the terminal: resizes, key bursts, Ctrl+C and SIGHUP while the user works.

The Textual app runs under `App.run_test()` pilots with the fast fake round pipeline. After
each fault the demonstrations finished so far are on disk and a new app resumes where the
user was. SIGHUP is a real signal sent to this process, handled by the app's handler.
"""

from __future__ import annotations

import os
import random
import signal
import threading
from pathlib import Path

import pytest
from fault_helpers import Cases
from textual import events

from engine.session import SessionStore, session_status
from tests.tui.conftest import build_app, play_one, saved_session, wait_until
from tests.tui.fakes import fake_round_runner
from wumpus_tui.screens.confirm import ConfirmScreen
from wumpus_tui.screens.demonstration import DemonstrationScreen
from wumpus_tui.screens.too_small import TooSmallScreen
from wumpus_tui.screens.training import TrainingScreen


def on_disk(folder: Path):
    """The one session of the folder, read back from its file."""
    [entry] = SessionStore(folder).list()
    assert entry.ok, entry.error
    return SessionStore(folder).load(entry.id)


async def resumes_at_demonstration(folder: Path, number: int, counted: int | None = None) -> None:
    """A fresh app opens the newest session at game `number`, with `counted` games of the
    round counted (default: every game before it)."""
    app = build_app(folder)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")
        assert isinstance(app.screen, DemonstrationScreen)
        heading = str(app.screen.query_one("#demo-heading").render())
        counted = number - 1 if counted is None else counted
        assert f"Game {number} · {counted} of 15 counted" in heading, heading
        await pilot.press("q")


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    """An empty sessions folder."""
    path = tmp_path / "sessions"
    path.mkdir()
    return path


async def test_resize_to_tiny_and_back_mid_game(folder: Path, cases: Cases) -> None:
    app = build_app(folder)
    rng = random.Random(3)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("n", "enter")
        await play_one(pilot, app)
        await pilot.press("down")  # a game under way
        steps = len(app.screen.episode.steps)
        for _ in range(cases(6, 60)):
            await pilot.resize_terminal(rng.randint(1, 59), rng.randint(1, 19))
            await pilot.pause()
            assert isinstance(app.screen, TooSmallScreen)
            await pilot.press("down", "right")  # keys while covered change nothing
            await pilot.resize_terminal(rng.randint(80, 200), rng.randint(24, 60))
            await pilot.pause()
            assert isinstance(app.screen, DemonstrationScreen)
            assert len(app.screen.episode.steps) == steps
        await pilot.resize_terminal(80, 24)
        await play_one(pilot, app)
        await pilot.press("q")
    assert len(on_disk(folder).demonstrations) == 2
    await resumes_at_demonstration(folder, 3)


async def test_a_burst_of_keys_and_a_paste(folder: Path, cases: Cases) -> None:
    app = build_app(folder)
    rng = random.Random(11)
    keys = ["up", "down", "left", "right", "w", "a", "s", "d", "h", "j", "k", "l", "r"]
    keys += ["escape", "tab", "x", "1", "space"]
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("n", "enter")
        for _ in range(cases(2, 30)):
            app.screen.post_message(events.Paste("hjkl" * 50 + "q\x03\x1b[A" * 10))
            await pilot.press(*rng.choices(keys, k=30))
            if isinstance(app.screen, ConfirmScreen):  # Esc asks before leaving (issue 13)
                await pilot.press("n")
            if not isinstance(app.screen, DemonstrationScreen):  # all 15 given: trained
                assert len(app.session.demonstrations) == 15, app.screen
                break
        given = len(app.session.demonstrations)
        assert app.is_running
        await pilot.press("q")
        if app.is_running and isinstance(app.screen, ConfirmScreen):
            await pilot.press("y")  # q during a game asks first (issue 13)
    session = on_disk(folder)
    assert len(session.demonstrations) == given
    assert [d.id for d in session.demonstrations] == [f"d{i:03d}" for i in range(given)]
    if given < 15:
        # x (now "leave out", issue 11) may have left a finished game out: it does not count.
        counted = session_status(session).demonstrations_given
        await resumes_at_demonstration(folder, given + 1, counted)


def send_sighup() -> None:
    """SIGHUP to this process, once the app's handler is installed (else it would kill us)."""
    assert signal.getsignal(signal.SIGHUP) not in (signal.SIG_DFL, signal.SIG_IGN, None)
    os.kill(os.getpid(), signal.SIGHUP)


async def test_sighup_during_a_demonstration(folder: Path) -> None:
    app = build_app(folder, handle_signals=True)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("n", "enter")
        for _ in range(2):
            await play_one(pilot, app)
        await pilot.press("right")  # a game under way (unless the monster ends it)
        given = len(app.session.demonstrations)
        send_sighup()
        await wait_until(pilot, lambda: not app.is_running or app._exit_renderables is not None)
    assert app.return_code == 129
    assert len(on_disk(folder).demonstrations) == given >= 2
    await resumes_at_demonstration(folder, given + 1)


async def test_sighup_and_ctrl_c_during_training(folder: Path) -> None:
    saved_session(folder, demonstrations=15)
    gate = threading.Event()
    app = build_app(folder, handle_signals=True, round_runner=fake_round_runner(gate=gate))
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")  # resume: trains
        assert isinstance(app.screen, TrainingScreen)
        await wait_until(pilot, lambda: app.latest_progress is not None)
        await pilot.press("ctrl+c", "n")  # asked, kept training
        assert app.round_running
        send_sighup()
        await wait_until(pilot, lambda: not app.is_running or app._exit_renderables is not None)
    gate.set()
    session = on_disk(folder)
    assert len(session.demonstrations) == 15
    assert session_status(session).phase == "training"
    gate_again = threading.Event()
    again = build_app(folder, round_runner=fake_round_runner(gate=gate_again))
    async with again.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")
        assert isinstance(again.screen, TrainingScreen)  # back where it was: training
        gate_again.set()
        await wait_until(pilot, lambda: not again.round_running)
        await pilot.press("q")
    assert on_disk(folder).rounds[0].evaluation is not None


def test_the_default_round_runner_fits_the_pipeline(monkeypatch: pytest.MonkeyPatch) -> None:
    """Issue 7: the app's runner once called the pipeline with arguments it does not take."""
    import inspect

    from fault_helpers import sample_session

    from engine import loop
    from tests.tui.fakes import fill_round
    from wumpus_tui.pipeline import default_round_runner

    real = loop.round_stages

    def checked(*args: object, **kwargs: object) -> object:
        inspect.signature(real).bind(*args, **kwargs)  # TypeError when the call does not fit
        yield fill_round(args[0], 0)  # type: ignore[arg-type]  # a new session per stage

    monkeypatch.setattr(loop, "round_stages", checked)
    session = sample_session(demonstrations=15, rounds=0)
    yielded = list(
        default_round_runner(
            session,
            explainer_settings=None,
            progress=lambda info: None,
            should_stop=lambda: False,
        )
    )
    assert [len(s.rounds) for s in yielded] == [1]  # the app gets each stage's session
    assert yielded[0].rounds[0].evaluation is not None
    assert session.rounds == []  # the runner never mutates its argument
