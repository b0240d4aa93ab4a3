"""Snapshot tests of every screen at 80x24 (and some at 120x40): seeds fixed, blink off,
workers awaited, no real times or paths on screen. Grouped by screen; each key press says why."""

from __future__ import annotations

import threading
from pathlib import Path

from textual.widgets import Input, TextArea

from tests.tui.conftest import build_app, play_one, saved_session, wait_until
from tests.tui.fakes import fake_round_runner
from wumpus_tui.messages import RoundFailed

LARGE = (120, 40)


async def no_blink(pilot) -> None:
    """Stop every input cursor from blinking (a blink would make snapshots flaky)."""
    for field in pilot.app.screen.query(Input):
        field.cursor_blink = False
    for area in pilot.app.screen.query(TextArea):
        area.cursor_blink = False
    await pilot.pause()


# -- home ----------------------------------------------------------------------------------


def test_home_empty(snap_compare, sessions_dir: Path) -> None:
    assert snap_compare(build_app(sessions_dir))


def test_home_with_sessions_and_examples(snap_compare, sessions_dir: Path, tmp_path: Path):
    saved_session(sessions_dir, "Alice", demonstrations=7)
    saved_session(sessions_dir, "Bob", rounds=2, reviewed=True)
    examples = tmp_path / "examples"
    examples.mkdir()
    saved_session(examples, "Example: one round, a monster problem", rounds=1, reviewed=True)
    app = build_app(sessions_dir, examples_dir=examples)
    assert snap_compare(app)


def test_home_large(snap_compare, sessions_dir: Path) -> None:
    saved_session(sessions_dir, "Alice", demonstrations=7)
    assert snap_compare(build_app(sessions_dir), terminal_size=LARGE)


def test_too_small_message(snap_compare, sessions_dir: Path) -> None:
    assert snap_compare(build_app(sessions_dir), terminal_size=(50, 16))


# -- new session and demonstration ----------------------------------------------------------


def test_new_session_form(snap_compare, sessions_dir: Path) -> None:
    async def open_form(pilot) -> None:
        await pilot.press("n")  # n: the new-session form
        await no_blink(pilot)

    assert snap_compare(build_app(sessions_dir), run_before=open_form)


def test_demonstration_first(snap_compare, sessions_dir: Path) -> None:
    # n, Enter: a new session with the defaults, straight to demonstration 1 of 15
    assert snap_compare(build_app(sessions_dir), press=["n", "enter"])


def test_demonstration_after_two_moves(snap_compare, sessions_dir: Path) -> None:
    # down (arrow) and j (hjkl): two steps down
    assert snap_compare(build_app(sessions_dir), press=["n", "enter", "down", "j"])


def test_demonstration_slippery_large(snap_compare, sessions_dir: Path) -> None:
    saved_session(sessions_dir, "Slippery", demonstrations=8, slip=0.2)
    # Enter resumes at demonstration 9 of 15
    assert snap_compare(build_app(sessions_dir), press=["enter"], terminal_size=LARGE)


def test_demonstration_high_contrast(snap_compare, sessions_dir: Path) -> None:
    # f2: the high-contrast theme
    assert snap_compare(build_app(sessions_dir), press=["n", "enter", "f2", "right"])


def test_demonstration_ending_question(snap_compare, sessions_dir: Path) -> None:
    # down, right: a step into the hole at (1,1) asks first (the same key would step in)
    assert snap_compare(build_app(sessions_dir), press=["n", "enter", "down", "right"])


def test_demonstration_stall_notice(snap_compare, sessions_dir: Path) -> None:
    # 15 times up, into the top edge: 15 waits in a row bring the stall notice
    assert snap_compare(build_app(sessions_dir), press=["n", "enter", *["up"] * 15])


def test_demonstration_round_complete_small(snap_compare, sessions_dir: Path) -> None:
    # 60x20 after the round's last game: every footer key drawn whole
    saved_session(sessions_dir, "Alice", demonstrations=14)

    async def last_game(pilot) -> None:
        await pilot.press("enter")
        await play_one(pilot, pilot.app)
        await pilot.pause()

    assert snap_compare(build_app(sessions_dir), run_before=last_game, terminal_size=(60, 20))


def test_help(snap_compare, sessions_dir: Path) -> None:
    # ?: every key of the demonstration screen
    assert snap_compare(build_app(sessions_dir), press=["n", "enter", "question_mark"])


# -- training -------------------------------------------------------------------------------


def _training_app(sessions_dir: Path):
    saved_session(sessions_dir, "Alice", demonstrations=15)
    gate = threading.Event()  # never set: the worker holds at iteration 12 of 20
    return build_app(sessions_dir, round_runner=fake_round_runner(gate=gate, hold_at=12))


async def _until_held(pilot) -> None:
    await pilot.press("enter")  # resume: all 15 games given, so training starts
    await wait_until(pilot, lambda: (pilot.app.latest_progress or [None])[0] is not None)
    # Iteration 12 of 20: the bar at 60% of the round (the 11th is at 55%).
    await wait_until(pilot, lambda: pilot.app.latest_progress[0].overall >= 0.595)
    await pilot.pause()


def test_training_progress(snap_compare, sessions_dir: Path) -> None:
    assert snap_compare(_training_app(sessions_dir), run_before=_until_held)


def test_training_cancel_question(snap_compare, sessions_dir: Path) -> None:
    async def ask(pilot) -> None:
        await _until_held(pilot)
        await pilot.press("ctrl+c")  # ctrl+c asks before cancelling

    assert snap_compare(_training_app(sessions_dir), run_before=ask)


def test_training_cancelled(snap_compare, sessions_dir: Path) -> None:
    async def cancel(pilot) -> None:
        await _until_held(pilot)
        await pilot.press("c", "y")  # c then y: cancel the training
        await wait_until(pilot, lambda: not pilot.app.round_running)
        await pilot.pause()

    assert snap_compare(_training_app(sessions_dir), run_before=cancel)


# -- results, replay, rating, interview ------------------------------------------------------


def test_results_with_contradiction(snap_compare, sessions_dir: Path) -> None:
    # An LLM reply that misreads the chart, with the warning `engine.explanation.checks`
    # really gives (issue 13: the offline explainer cannot contradict itself).
    saved_session(sessions_dir, "Alice", rounds=1, contradiction=True)
    assert snap_compare(build_app(sessions_dir), press=["enter"])


def test_results_at_its_best(snap_compare, sessions_dir: Path) -> None:
    # Round 1 of an agent that wins every game at slip 0 (issue 20): the heading and the
    # text say it is at its best, no advice, no pull marked wrong in the chart.
    saved_session(sessions_dir, "Alice", rounds=2, last_win=1.0)
    assert snap_compare(build_app(sessions_dir), press=["enter"])


def test_results_round_two_large(snap_compare, sessions_dir: Path) -> None:
    # The offline explainer's own text and checks for round 2, with its Details part.
    saved_session(sessions_dir, "Alice", rounds=2)
    assert snap_compare(build_app(sessions_dir), press=["enter"], terminal_size=LARGE)


def test_results_narrow_side_panel(snap_compare, sessions_dir: Path) -> None:
    # 60x20: one column at a time; Tab shows the chart and the rounds (issue 13).
    saved_session(sessions_dir, "Alice", rounds=2)
    assert snap_compare(build_app(sessions_dir), press=["enter", "tab"], terminal_size=(60, 20))


def test_games_list(snap_compare, sessions_dir: Path) -> None:
    # g: the session's games; home, x: leave game 1 out (issue 11)
    saved_session(sessions_dir, "Alice", rounds=1)
    assert snap_compare(build_app(sessions_dir), press=["enter", "g", "home", "x"])


def test_demonstration_small(snap_compare, sessions_dir: Path) -> None:
    # 60x20: a smaller grid and the whole panel (issue 13)
    assert snap_compare(build_app(sessions_dir), press=["n", "enter"], terminal_size=(60, 20))


def test_replay(snap_compare, sessions_dir: Path) -> None:
    saved_session(sessions_dir, "Alice", rounds=1)
    # w: watch (starts paused in tests); n: next game
    assert snap_compare(build_app(sessions_dir), press=["enter", "w", "n"])


def test_rating(snap_compare, sessions_dir: Path) -> None:
    saved_session(sessions_dir, "Alice", rounds=1)
    # c: correct, which asks for the rating first
    assert snap_compare(build_app(sessions_dir), press=["enter", "c"])


def test_corrective_demonstration(snap_compare, sessions_dir: Path) -> None:
    saved_session(sessions_dir, "Alice", rounds=1)
    # c, 5: rated 5, then corrective demonstration 1 of 5
    assert snap_compare(build_app(sessions_dir), press=["enter", "c", "5"])


def test_interview(snap_compare, sessions_dir: Path) -> None:
    saved_session(sessions_dir, "Alice", rounds=1)

    async def finish(pilot) -> None:
        await pilot.press("enter", "f", "6")  # f: finish, rated 6: the closing questions
        await pilot.press(*"It was clear")
        await no_blink(pilot)

    assert snap_compare(build_app(sessions_dir), run_before=finish)


def test_error_screen(snap_compare, sessions_dir: Path, monkeypatch) -> None:
    # The log's path is shown from ~: a fixed home makes it the same on every run.
    monkeypatch.setenv("HOME", str(sessions_dir.parent))
    saved_session(sessions_dir, "Alice", demonstrations=15)
    gate = threading.Event()
    app = build_app(sessions_dir, round_runner=fake_round_runner(gate=gate, hold_at=5))

    async def fail(pilot) -> None:
        await pilot.press("enter")  # resume: training starts
        await wait_until(pilot, lambda: pilot.app.latest_progress is not None)
        error = RuntimeError("the reward network diverged (loss is NaN)")
        details = "Traceback (most recent call last):\n  ...\nRuntimeError: diverged"
        run = pilot.app.rounds.run  # the run the App listens to
        pilot.app.post_message(RoundFailed(run, error, details))  # as the worker would
        await pilot.pause()

    assert snap_compare(app, run_before=fail)


def test_demonstration_no_color(snap_compare, sessions_dir: Path, monkeypatch) -> None:
    monkeypatch.setenv("NO_COLOR", "1")  # letters carry the meaning without colour
    assert snap_compare(build_app(sessions_dir), press=["n", "enter", "down"])
