"""Fixtures of the TUI tests: a sessions folder, sessions built from records, key helpers."""

from __future__ import annotations

from pathlib import Path

import pytest

from engine.session import Session, SessionStore, WorldSettings
from engine.stages import Stage
from tests.tui.fakes import FIXED_TIME, add_demonstrations, fill_round, fixed_clock
from wumpus_tui.app import WumpusApp
from wumpus_tui.factory import make_app

PATH_KEYS = ("down", "down", "right", "down", "right", "right")
"""The 6-step path to the goal in the deterministic world (the monster may still eat A)."""


@pytest.fixture
def sessions_dir(tmp_path: Path) -> Path:
    """An empty sessions folder of this test."""
    folder = tmp_path / "sessions"
    folder.mkdir()
    return folder


def build_app(sessions_dir: Path, **options: object) -> WumpusApp:
    """The app as tests run it: fixed seed and clock, the fake pipeline, no examples."""
    from tests.tui.fakes import fake_round_runner

    options.setdefault("round_runner", fake_round_runner())
    options.setdefault("examples_dir", None)
    options.setdefault("replay_autoplay", False)
    options.setdefault("warm_up", False)
    options.setdefault("explainer_settings", None)
    return make_app(sessions_dir, seed=0, clock=fixed_clock, **options)


def saved_session(
    folder: Path,
    name: str = "Alice",
    *,
    demonstrations: int = 0,
    rounds: int = 0,
    slip: float = 0.0,
    reviewed: bool = False,
    contradiction: bool = False,
    last_win: float | None = None,
) -> Session:
    """Write a session with `demonstrations` for round 0 and `rounds` finished rounds.

    Each finished round but the last is rated and followed by its 5 corrective ones. With
    `contradiction` the last round's explanation is an LLM reply the real checks contradict;
    `last_win` sets the last round's win rate (1.0 at slip 0: an agent at its best).
    """
    store = SessionStore(folder)
    session = store.new_session(name, world=WorldSettings(slip=slip))
    session = session.changed(created_at=FIXED_TIME)
    session = add_demonstrations(session, demonstrations or (15 if rounds else 0), 0)
    for index in range(rounds):
        if index > 0:
            session = add_demonstrations(session, 5, index, seed=index)
        last = index == rounds - 1
        win = [0.52, 0.74, 0.9][index % 3]
        if last and last_win is not None:
            win = last_win
        session = fill_round(session, index, win=win, contradiction=contradiction and last)
        if index < rounds - 1:
            record = session.rounds[index]
            stages = [*record.stages_done, Stage.REVIEW, Stage.RATE]
            session = session.with_round_changes(
                index, rating=4 + index, choice="correct", stages_done=stages
            )
    if reviewed and session.rounds:
        stages = [*session.rounds[-1].stages_done, Stage.REVIEW]
        session = session.with_round_changes(-1, stages_done=stages)
    store.save(session)
    return session


async def play_one(pilot: object, app: WumpusApp) -> None:
    """Play the path until one more demonstration is saved (restarting after being eaten)."""
    screen = app.screen
    if getattr(screen, "game_over", False):
        await pilot.press("space")  # leave the last game's board for a new game
    before = len(app.session.demonstrations)
    for _ in range(20):
        for key in PATH_KEYS:
            await pilot.press(key)
            if getattr(getattr(screen, "guard", None), "pending", None) is not None:
                await pilot.press(key)  # "the monster is there": the same key again steps on
            if app.session is None or len(app.session.demonstrations) != before:
                return
    raise AssertionError("no demonstration finished after 20 tries")


async def play_round(pilot: object, app: WumpusApp, games: int) -> None:
    """Play a round's `games` games, see the last board stay on screen, then Space: train."""
    for _ in range(games):
        await play_one(pilot, app)
    screen = app.screen
    assert getattr(screen, "round_complete", False), "the last game's board was not kept"
    assert "Press Space to teach the agent" in str(screen.query_one("#demo-last").render())
    await pilot.press("space")


async def wait_until(pilot: object, condition: object, timeout: float = 10.0) -> None:
    """Let the app run until `condition()` holds (workers and messages included)."""
    import asyncio
    import time

    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError("timed out waiting for the app")
        await pilot.pause(0.02)
        await asyncio.sleep(0)
