"""Pilot tests of the whole loop by keys: new session, 15 games, training, results, replay,
rating, 5 corrective games, round 2; quit and resume; ctrl+c and keys while training."""

from __future__ import annotations

import threading
from pathlib import Path

from engine.session import SessionStore, session_status
from tests.tui.conftest import build_app, play_one, play_round, saved_session, wait_until
from tests.tui.fakes import fake_round_runner
from wumpus_tui.screens.confirm import ConfirmScreen
from wumpus_tui.screens.demonstration import DemonstrationScreen
from wumpus_tui.screens.help import HelpScreen
from wumpus_tui.screens.home import HomeScreen
from wumpus_tui.screens.interview import InterviewScreen
from wumpus_tui.screens.notice import NoticeScreen
from wumpus_tui.screens.rating import RatingScreen
from wumpus_tui.screens.replay import ReplayScreen
from wumpus_tui.screens.results import ResultsScreen
from wumpus_tui.screens.training import TrainingScreen


def only_session(folder: Path):
    """The one session of the folder, read from disk."""
    [entry] = SessionStore(folder).list()
    return SessionStore(folder).load(entry.id)


async def test_whole_loop_by_keys(sessions_dir: Path) -> None:
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("n")  # the new-session form
        await pilot.press("enter")  # accept the defaults
        assert isinstance(app.screen, DemonstrationScreen)
        await play_round(pilot, app, 15)
        await wait_until(pilot, lambda: isinstance(app.screen, ResultsScreen))
        assert len(only_session(sessions_dir).demonstrations) == 15
        await pilot.press("w")  # watch the learned policy
        assert isinstance(app.screen, ReplayScreen)
        await pilot.press("space", "n", "plus", "escape")  # play, next game, faster, back
        assert isinstance(app.screen, ResultsScreen)
        await pilot.press("c")  # correct: the rating comes first
        assert isinstance(app.screen, RatingScreen)
        await pilot.press("5")
        assert isinstance(app.screen, DemonstrationScreen)
        assert "of 5" in str(app.screen.query_one("#demo-heading").render())
        await play_round(pilot, app, 5)
        await wait_until(pilot, lambda: isinstance(app.screen, ResultsScreen))
        assert app.screen.round_index == 1
        await pilot.press("f", "6")  # finish, rated 6
        assert isinstance(app.screen, InterviewScreen)
        await pilot.press(*"yes", "enter", *"mostly", "ctrl+s")
        assert isinstance(app.screen, NoticeScreen)  # "Saved, thank you" stays until read
        await pilot.press("enter")
        assert isinstance(app.screen, ResultsScreen) and app.screen.finished
    session = only_session(sessions_dir)
    assert len(session.demonstrations) == 20
    assert [r.rating for r in session.rounds] == [5, 6]
    assert [r.choice for r in session.rounds] == ["correct", "finish"]
    assert len(session.rounds[1].training_set) == 15
    assert session.interview.answers == {"understood": "yes", "helpful": "mostly"}
    assert session_status(session).phase == "finished"


async def test_quit_and_resume_lands_at_the_same_place(sessions_dir: Path) -> None:
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("n", "enter")
        for _ in range(3):
            await play_one(pilot, app)
        await pilot.press("space", "down")  # an unfinished game is not a demonstration
        # The App's session replaced in memory only: just q's save writes it.
        app.replace_session(app.session.changed(name="Renamed before q"))
        await pilot.press("f1", "ctrl+q")  # quit from the help above the game
    assert app.return_code == 0
    assert app.farewell == (
        'Saved "Renamed before q": Round 0 · Game 4 · 3 of 15 counted. The game you had '
        "started was not kept.\nRun wumpus-tui to go on where you stopped."
    )
    assert len(only_session(sessions_dir).demonstrations) == 3
    assert only_session(sessions_dir).name == "Renamed before q"
    again = build_app(sessions_dir)
    async with again.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")  # the newest session is highlighted
        assert isinstance(again.screen, DemonstrationScreen)
        heading = str(again.screen.query_one("#demo-heading").render())
        assert "Round 0 · Game 4 · 3 of 15 counted" in heading
        again.replace_session(again.session.changed(name="Renamed before ctrl+q"))
        await pilot.press("ctrl+q")  # ctrl+q saves and quits too
    assert again.return_code == 0
    assert only_session(sessions_dir).name == "Renamed before ctrl+q"


async def test_resume_results_of_round_two(sessions_dir: Path) -> None:
    saved_session(sessions_dir, rounds=2, reviewed=True)
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")
        assert isinstance(app.screen, ResultsScreen)
        assert app.screen.round_index == 1


async def test_ctrl_c_during_training_keeps_every_demonstration(sessions_dir: Path) -> None:
    saved_session(sessions_dir, demonstrations=15)
    gate = threading.Event()
    app = build_app(sessions_dir, round_runner=fake_round_runner(gate=gate, hold_at=10))
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")  # resume: 15 games given, so it trains
        assert isinstance(app.screen, TrainingScreen)
        await wait_until(pilot, lambda: app.latest_progress is not None)
        await pilot.press("question_mark")  # help while the worker runs
        assert isinstance(app.screen, HelpScreen)
        await pilot.press("escape")
        await pilot.press("ctrl+c")
        assert isinstance(app.screen, ConfirmScreen)
        await pilot.press("n")  # keep training
        assert app.round_running
        await pilot.press("c")  # the cancel key asks the same question
        await pilot.press("y")
        await wait_until(pilot, lambda: not app.round_running)
        assert isinstance(app.screen, TrainingScreen)
        assert "cancelled" in str(app.screen.query_one("#training-status").render())
        assert "training stopped" in str(app.screen.query_one("#training-heading").render())
        screen = app.screen
        await pilot.press("enter")  # train again (held until the gate opens)
        assert "is learning" in str(screen.query_one("#training-heading").render())
        gate.set()
        await wait_until(pilot, lambda: isinstance(app.screen, ResultsScreen))
    session = only_session(sessions_dir)
    assert len(session.demonstrations) == 15
    assert session.rounds[0].evaluation is not None


async def test_quit_while_training_saves(sessions_dir: Path) -> None:
    saved_session(sessions_dir, demonstrations=15)
    gate = threading.Event()
    app = build_app(sessions_dir, round_runner=fake_round_runner(gate=gate))
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")
        await wait_until(pilot, lambda: app.latest_progress is not None)
        # The worker has yielded nothing yet; the App's own change is saved by q.
        app.replace_session(app.session.changed(name="Renamed while training"))
        await pilot.press("q")
    assert app.return_code == 0
    session = only_session(sessions_dir)
    assert len(session.demonstrations) == 15
    assert session.name == "Renamed while training"  # q saved after stopping the worker


async def test_ctrl_c_without_work_does_nothing(sessions_dir: Path) -> None:
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("n", "enter", "down")
        await pilot.press("ctrl+c")
        assert isinstance(app.screen, DemonstrationScreen)
        assert app.is_running


async def test_escape_is_never_destructive_while_playing(sessions_dir: Path) -> None:
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("n", "enter")
        await play_one(pilot, app)
        await pilot.press("space", "right")
        steps = len(app.screen.episode.steps)
        assert steps == 1
        await pilot.press("escape")  # asks first (issue 13) ...
        assert isinstance(app.screen, ConfirmScreen)
        assert "not kept" in str(app.screen.query_one("#confirm-message").render())
        await pilot.press("escape")  # ... and a second Esc (or n) answers no
        assert isinstance(app.screen, DemonstrationScreen)
        assert len(app.screen.episode.steps) == steps
        assert len(app.session.demonstrations) == 1


async def test_escape_then_yes_leaves_for_home_with_the_games_saved(sessions_dir: Path) -> None:
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("n", "enter")
        await play_one(pilot, app)
        await pilot.press("space", "right", "escape", "y")
        assert isinstance(app.screen, HomeScreen)
        (saved,) = SessionStore(sessions_dir).list()
        assert saved.status.describe() == "Demonstration 2 of 15"


async def test_q_during_a_game_asks_before_dropping_it(sessions_dir: Path) -> None:
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("n", "enter", "right", "q")
        assert isinstance(app.screen, ConfirmScreen)
        await pilot.press("n")
        assert isinstance(app.screen, DemonstrationScreen) and app.is_running
        assert len(app.screen.episode.steps) == 1
        await pilot.press("q", "y")
        await wait_until(pilot, lambda: not app.is_running)
    assert app.farewell is not None and "not kept" in app.farewell


async def test_all_move_keys_move(sessions_dir: Path) -> None:
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("n", "enter")
        for key in ("s", "j", "down"):  # three ways down; a wall stops nothing but moves
            await pilot.press("r", key)
            assert app.screen.episode.agent == 4, key
        for key in ("d", "l", "right"):
            await pilot.press("r", key)
            assert app.screen.episode.agent == 1, key


async def test_high_contrast_is_remembered(sessions_dir: Path) -> None:
    app = build_app(sessions_dir)
    async with app.run_test() as pilot:
        await pilot.press("f2")
        assert app.theme == "wumpus-high-contrast"
    again = build_app(sessions_dir)
    async with again.run_test() as pilot:
        await pilot.pause()
        assert again.theme == "wumpus-high-contrast"


async def test_typing_q_in_a_field_does_not_quit(sessions_dir: Path) -> None:
    app = build_app(sessions_dir)
    async with app.run_test() as pilot:
        await pilot.press("n", *"quiz?")
        assert app.is_running
        assert app.screen.query_one("#name").value == "quiz?"
        await pilot.press("enter")
    assert only_session(sessions_dir).name == "quiz?"


async def test_example_opens_as_a_copy(sessions_dir: Path, tmp_path: Path) -> None:
    examples = tmp_path / "examples"
    examples.mkdir()
    original = saved_session(examples, "Example: two rounds", rounds=2, reviewed=True)
    before = (examples / f"{original.id}.json").read_bytes()
    app = build_app(sessions_dir, examples_dir=examples)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("e", "enter")
        assert isinstance(app.screen, ResultsScreen)
        await pilot.press("c", "3")
    assert (examples / f"{original.id}.json").read_bytes() == before
    copy = only_session(sessions_dir)
    assert copy.id != original.id and copy.rounds[1].rating == 3


async def test_each_copy_of_an_example_has_its_own_name(sessions_dir: Path, tmp_path: Path) -> None:
    examples = tmp_path / "examples"
    examples.mkdir()
    saved_session(examples, "Example: two rounds", rounds=2, reviewed=True)
    for _ in range(2):
        app = build_app(sessions_dir, examples_dir=examples)
        async with app.run_test(size=(80, 24)) as pilot:
            await pilot.press("e", "enter")
            assert isinstance(app.screen, ResultsScreen)
            await pilot.press("q")
    names = sorted(entry.name for entry in SessionStore(sessions_dir).list())
    assert names == ["Example: two rounds (copy 1)", "Example: two rounds (copy 2)"]
