"""Screens post what the user did; the App alone changes and saves the session, off the event
loop (issue 15): a slow disk never freezes the screen, a key typed during the save waits for
it, and a failed save says so without losing the game."""

from __future__ import annotations

import asyncio
import threading
import time
from pathlib import Path
from typing import Any

from textual import events

from engine.session import SessionStore, Storage
from engine.stages import Stage
from tests.tui.conftest import PATH_KEYS, build_app, play_one, saved_session, wait_until
from tests.tui.fakes import FullDisk, fake_round_runner
from wumpus_tui.screens.demonstration import DemonstrationScreen
from wumpus_tui.screens.error import ErrorScreen
from wumpus_tui.screens.games import GamesScreen
from wumpus_tui.screens.results import ResultsScreen
from wumpus_tui.session_edits import GameExclusionChanged, RoundChanged


class SlowDisk(Storage):
    """Storage whose writes take `seconds` and note the thread that made them."""

    def __init__(self, seconds: float, gate: threading.Event | None = None) -> None:
        self.seconds = seconds
        self.gate = gate
        """When given, a write waits for it (up to 10 s) instead of `seconds`: a test that
        must act during a write holds it open for as long as it needs, on a loaded machine
        too."""
        self.started = threading.Event()
        """Set when a write has begun (so the App is saving)."""
        self.writers: list[str] = []
        self.spans: list[tuple[float, float]] = []
        """When each write started and ended (monotonic seconds)."""

    def write_new(self, path: Any, data: bytes) -> None:
        """Write after a wait, like a busy or remote disk."""
        self.writers.append(threading.current_thread().name)
        start = time.monotonic()
        self.started.set()
        if self.gate is not None:
            self.gate.wait(10.0)
        else:
            time.sleep(self.seconds)
        super().write_new(path, data)
        self.spans.append((start, time.monotonic()))


def _on_disk(folder: Path) -> Any:
    (entry,) = SessionStore(folder).list()
    return SessionStore(folder).load(entry.path)


def _burst(app: Any, keys: list[str]) -> None:
    """Send keys all at once, as a fast typist or a laggy SSH link does."""
    for key in keys:
        event = events.Key(key, key if len(key) == 1 else None)
        event.set_sender(app)
        app._driver.send_message(event)


async def test_a_finished_game_is_saved_in_a_thread_and_the_screen_keeps_drawing(
    sessions_dir: Path,
) -> None:
    saved_session(sessions_dir)
    disk = SlowDisk(0.3)
    app = build_app(sessions_dir, store=SessionStore(sessions_dir, storage=disk))
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")
        disk.writers.clear()
        ticks: list[float] = []
        timer = app.set_interval(0.02, lambda: ticks.append(time.monotonic()))
        await play_one(pilot, app)
        timer.stop()
        screen = app.screen
        assert isinstance(screen, DemonstrationScreen)
        assert "Saved." in str(screen.query_one("#demo-last").render())
    assert disk.writers and threading.main_thread().name not in disk.writers
    # The event loop ran on while the 0.3 s write went on: its timer fired during the write.
    (start, end), *_ = disk.spans
    assert any(start < tick < end for tick in ticks)
    assert len(_on_disk(sessions_dir).demonstrations) == 1


async def test_a_key_typed_while_the_rounds_last_game_is_saved_waits_for_the_save(
    sessions_dir: Path,
) -> None:
    """Space typed while the round's last game is being written acts on the saved session:
    the App takes the next key only after the save, so Space trains (the round is complete)
    instead of being read against a session without the game."""
    from wumpus_tui.screens.training import TrainingScreen

    saved_session(sessions_dir, demonstrations=14)
    disk = SlowDisk(0.3)
    app = build_app(
        sessions_dir,
        store=SessionStore(sessions_dir, storage=disk),
        round_runner=fake_round_runner(gate=threading.Event()),  # the round saves nothing
    )
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")
        screen = app.screen
        assert isinstance(screen, DemonstrationScreen)
        await pilot.press(*PATH_KEYS[:-1])
        assert not screen.game_over, "the path ended early: this test needs its last step"
        # Gated on events, not on time: the game's write is held open until the test lets it
        # finish, however slow the machine. (Not `wait_until`: a pilot's pause waits for the
        # App to be idle, that is for the save to end, so it cannot act during the write.)
        gate = threading.Event()
        disk.gate = gate
        disk.started.clear()
        _burst(app, [PATH_KEYS[-1]])
        while not disk.started.is_set():
            await asyncio.sleep(0.01)
        _burst(app, ["space"])  # during the write
        await asyncio.sleep(0.2)
        assert not isinstance(app.screen, TrainingScreen), "Space was read before the save"
        assert not disk.spans, "the write ended before the test let it"
        gate.set()
        await wait_until(pilot, lambda: isinstance(app.screen, TrainingScreen))
        seen = time.monotonic()
        (_, first_write_ended), *_ = disk.spans
        assert first_write_ended <= seen  # Space was taken after the game was on disk
        assert len(SessionStore(sessions_dir).load(app.current.path).demonstrations) == 15


async def test_a_game_the_disk_cannot_hold_is_kept_and_said_so(sessions_dir: Path) -> None:
    saved_session(sessions_dir)
    disk = FullDisk()
    app = build_app(sessions_dir, store=SessionStore(sessions_dir, storage=disk))
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")
        disk.full = True
        await play_one(pilot, app)
        await wait_until(pilot, lambda: isinstance(app.screen, ErrorScreen))
        await pilot.press("escape")
        screen = app.screen
        assert isinstance(screen, DemonstrationScreen)
        assert "Not saved yet" in str(screen.query_one("#demo-last").render())
        assert len(app.session.demonstrations) == 1  # kept in memory
        assert _on_disk(sessions_dir).demonstrations == []
        disk.full = False  # space is back: the quit's save writes the game
        await pilot.press("q")
    assert app.return_code == 0
    assert len(_on_disk(sessions_dir).demonstrations) == 1


async def test_leaving_a_game_out_the_disk_cannot_hold_changes_nothing(
    sessions_dir: Path,
) -> None:
    """Unlike a game, an exclusion can simply be asked again: a failed save leaves the game
    counted, in memory and on disk, and the footer still offers x."""
    saved_session(sessions_dir)
    disk = FullDisk()
    app = build_app(sessions_dir, store=SessionStore(sessions_dir, storage=disk))
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")
        await play_one(pilot, app)
        disk.full = True
        await pilot.press("x")
        await wait_until(pilot, lambda: isinstance(app.screen, ErrorScreen))
        await pilot.press("escape")
        screen = app.screen
        assert isinstance(screen, DemonstrationScreen) and not screen.saving
        assert [d.excluded for d in app.session.demonstrations] == [False]
        assert "Left out" not in str(screen.query_one("#demo-last").render())
        offered = {a.binding.description: k for k, a in screen.active_bindings.items()}
        assert offered.get("Leave out") == "x"
        disk.full = False
        await pilot.press("x")  # asked again, with space back
        assert [d.excluded for d in app.session.demonstrations] == [True]
    assert [d.excluded for d in _on_disk(sessions_dir).demonstrations] == [True]


async def test_an_edit_from_a_screen_that_has_left_is_dropped(sessions_dir: Path) -> None:
    """The games list posts a change and is closed before the App takes it: the change is
    not made (the session open then may be another one) and nobody is called back."""
    saved_session(sessions_dir, demonstrations=3)
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter", "space", "down", "down")  # a game begun, then: the list
        app.push_screen(GamesScreen())
        await pilot.pause()
        games = app.screen
        assert isinstance(games, GamesScreen)
        replies: list[str | None] = []
        app.post_message(GameExclusionChanged(games, "d000", True, then=replies.append))
        app.pop_screen()  # before the App has handled the edit
        await pilot.pause()
        assert replies == []
        assert not app.session.demonstration("d000").excluded
    assert not _on_disk(sessions_dir).demonstration("d000").excluded


async def test_a_rating_the_disk_cannot_hold_is_kept_and_its_error_stays_on_screen(
    sessions_dir: Path,
) -> None:
    """The rating moves the session on (the corrective games) and the dialog that says the
    save failed is shown over that next screen, not closed by it."""
    saved_session(sessions_dir, rounds=1, reviewed=True)
    disk = FullDisk()
    app = build_app(sessions_dir, store=SessionStore(sessions_dir, storage=disk))
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")
        assert isinstance(app.screen, ResultsScreen)
        disk.full = True
        await pilot.press("c", "5")
        await wait_until(pilot, lambda: isinstance(app.screen, ErrorScreen))
        assert isinstance(app.screen_stack[-2], DemonstrationScreen)
        assert app.session.rounds[0].rating == 5  # kept in memory
        assert _on_disk(sessions_dir).rounds[0].rating is None
        disk.full = False
        await pilot.press("escape", "q")
    assert _on_disk(sessions_dir).rounds[0].rating == 5


async def test_rounds_stages_are_added_to_the_round_as_it_stands(sessions_dir: Path) -> None:
    """Two edits built from one view of the round (seen, then rated) keep both stages."""
    saved_session(sessions_dir, rounds=1)
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")
        results = app.screen
        assert isinstance(results, ResultsScreen)
        await pilot.pause()
        app.post_message(RoundChanged(results, 0, stages=(Stage.REVIEW,)))
        app.post_message(RoundChanged(results, 0, stages=(Stage.RATE,), rating=4))
        await pilot.pause()
        record = app.session.rounds[0]
        assert record.stages_done[-2:] == [Stage.REVIEW, Stage.RATE] and record.rating == 4
        assert record.stages_done.count(Stage.REVIEW) == 1


async def test_the_last_answer_then_ctrl_q_at_once_saves_the_interview_as_finished(
    sessions_dir: Path,
) -> None:
    """Enter on the last question and ctrl+q in one burst (a laggy SSH link): the quit
    waits for the answers to be stored, so the session is finished, not resumed into the
    questions; a second Enter in the burst stores them once."""
    from wumpus_tui.screens.interview import InterviewScreen

    saved_session(sessions_dir, rounds=1, reviewed=True)
    disk = SlowDisk(0.0)
    app = build_app(sessions_dir, store=SessionStore(sessions_dir, storage=disk))
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter", "f", "6")
        assert isinstance(app.screen, InterviewScreen)
        for _ in range(5):
            await pilot.press("enter")
        await pilot.press(*"yes")
        writes = len(disk.writers)
        _burst(app, ["enter", "enter", "ctrl+q"])
        await wait_until(pilot, lambda: not app.is_running)
    interview = _on_disk(sessions_dir).interview
    assert interview.completed_at is not None
    assert interview.answers == {"improve": "yes"}
    assert len(disk.writers) - writes == 2  # the answers once, then the quit's save


SESSION_WRITES = {
    "replace_session",
    "writer",
    "workspace",
    "with_demonstration",
    "with_round",
    "with_round_changes",
    "with_excluded",
    "changed",
    "model_copy",
}
"""What changes or saves a session: the App and its writer use these, a screen never does."""


def test_screens_and_widgets_never_change_or_save_the_session() -> None:
    import ast

    package = Path(__file__).parents[2] / "wumpus_tui"
    found = []
    for path in sorted([*package.glob("screens/*.py"), *package.glob("widgets/*.py")]):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Attribute) and node.attr in SESSION_WRITES:
                found.append(f"{path.name}:{node.lineno} .{node.attr}")
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
                receiver = ast.unparse(node.func.value)
                if node.func.attr == "save" and not receiver.endswith("settings"):
                    found.append(f"{path.name}:{node.lineno} {receiver}.save")
            if isinstance(node, ast.Assign | ast.AugAssign):
                targets = node.targets if isinstance(node, ast.Assign) else [node.target]
                for target in targets:
                    if isinstance(target, ast.Attribute) and target.attr == "session":
                        found.append(f"{path.name}:{node.lineno} assigns .session")
    assert found == []
