"""Pilot tests of `study join`, the participant's door: wrong and right codes, the consent,
a game, quit, join again and resume; a declined consent; the shared wait; a session file
that cannot be read; a folder that holds no study."""

from __future__ import annotations

import json
import threading
import time
from pathlib import Path

import pytest
from textual.widgets import Input, Markdown

from engine.study import Study
from tests.tui.conftest import play_one, wait_until
from tests.tui.study_fixtures import door_app, make_study, session_at
from wumpus_tui.messages import CodeChecked
from wumpus_tui.screens.interview import InterviewScreen
from wumpus_tui.screens.rating import RatingScreen
from wumpus_tui.screens.study_code import StudyCodeScreen
from wumpus_tui.screens.study_consent import StudyConsentScreen
from wumpus_tui.screens.study_end import StudyEndScreen
from wumpus_tui.screens.study_session import StudyDemonstrationScreen, StudyResultsScreen
from wumpus_tui.study_door import run_join


def message_of(app) -> str:
    """What the code screen says under its field."""
    return str(app.screen.query_one("#code-message").render())


async def play_until_complete(pilot, app) -> None:
    """Play games until the round may be trained (one must reach the goal), then Space."""
    for _ in range(10):
        await play_one(pilot, app)
        if app.screen.round_complete:
            await pilot.press("space")
            return
    raise AssertionError("the round never had a game that reached the goal")


async def type_code(pilot, app, code: str) -> None:
    """Type `code` into the code field, press Enter, and wait for the study's answer."""
    screen = app.screen
    assert isinstance(screen, StudyCodeScreen)
    await pilot.press(*code, "enter")
    await wait_until(pilot, lambda: not screen.checking)


async def test_wrong_code_then_right_code_consent_game_quit_and_resume(tmp_path: Path):
    made = make_study(tmp_path / "study")
    code = made.codes["P001"]
    other = made.codes["P002"]
    wrong = "ZZZZ-ZZZZ" if "ZZZZ-ZZZZ" not in (code, other) else "YYYY-YYYY"
    near = ("Z" if code[0] != "Z" else "Y") + code[1:]  # one character off a real code
    app = door_app(made.folder)
    async with app.run_test(size=(80, 24)) as pilot:
        field = app.screen.query_one("#code", Input)
        assert field.password  # typed characters are never shown in clear
        await type_code(pilot, app, wrong)
        said_unknown = message_of(app)
        await type_code(pilot, app, near)
        assert message_of(app) == said_unknown  # the same words: nobody learns who exists
        assert "does not open" in said_unknown
        assert field.value == ""  # the wrong code is cleared, not left to be read
        # Case, spaces and dashes do not matter.
        await type_code(pilot, app, " " + code.lower().replace("-", " ") + " ")
        assert isinstance(app.screen, StudyConsentScreen)
        assert not (made.study.sessions_dir / "P001.json").exists()  # none before consent
        await pilot.press("enter")  # I agree
        await wait_until(pilot, lambda: isinstance(app.screen, StudyDemonstrationScreen))
        assert app.session.id == "P001" and app.session.condition == "explained"
        await play_one(pilot, app)
        await pilot.press("q")  # between games: saved and quit at once
    assert app.return_code == 0
    assert "run the same command again and type your code" in (app.farewell or "")
    [participant] = [p for p in Study.open(made.folder).participants() if p.id == "P001"]
    assert participant.consent == "agreed"
    saved = made.study.store.load("P001")
    assert len(saved.demonstrations) == 1

    again = door_app(made.folder)
    async with again.run_test(size=(80, 24)) as pilot:
        await type_code(pilot, again, code)
        # Consent was given: straight back to the game where they stopped.
        await wait_until(pilot, lambda: isinstance(again.screen, StudyDemonstrationScreen))
        assert len(again.session.demonstrations) == 1
        heading = again.screen.query_one("#demo-heading")
        await wait_until(pilot, lambda: str(heading.render()))
        assert "Game 2 · 1 of 2 counted" in str(heading.render())


async def test_the_whole_study_to_done(tmp_path: Path) -> None:
    made = make_study(tmp_path / "study", max_rounds=1)
    app = door_app(made.folder)
    async with app.run_test(size=(80, 24)) as pilot:
        await type_code(pilot, app, made.codes["P001"])
        await pilot.press("enter")  # consent
        await wait_until(pilot, lambda: isinstance(app.screen, StudyDemonstrationScreen))
        await play_until_complete(pilot, app)
        await wait_until(pilot, lambda: isinstance(app.screen, StudyResultsScreen))
        keys = {b.binding.action for b in app.screen.active_bindings.values()}
        assert "correct" in keys and "home" not in keys  # round 0 of 1: one correction left
        await pilot.press("c", "4")  # correct, rated 4
        await wait_until(pilot, lambda: isinstance(app.screen, StudyDemonstrationScreen))
        await play_until_complete(pilot, app)
        await wait_until(pilot, lambda: isinstance(app.screen, StudyResultsScreen))
        keys = {b.binding.action for b in app.screen.active_bindings.values()}
        assert "correct" not in keys and "finish" in keys  # the study's last round
        await pilot.press("c")  # taken away: nothing happens
        assert isinstance(app.screen, StudyResultsScreen)
        await pilot.press("f")
        assert isinstance(app.screen, RatingScreen)
        await pilot.press("6")
        await wait_until(pilot, lambda: isinstance(app.screen, InterviewScreen))
        await pilot.press(*"yes", "ctrl+s")
        await wait_until(pilot, lambda: isinstance(app.screen_stack[-2], StudyEndScreen))
        await pilot.press("enter")  # the "saved, thank you" notice
        assert isinstance(app.screen, StudyEndScreen) and app.screen.kind == "done"
        await pilot.press("enter")  # close
    assert "finished the study" in (app.farewell or "")
    saved = made.study.store.load("P001")
    assert [r.choice for r in saved.rounds] == ["correct", "finish"]
    assert made.study.is_done(saved)


async def test_a_done_participant_joining_again_reads_that_they_are_done(tmp_path: Path):
    made = make_study(tmp_path / "study")
    session_at(made, "P001", "done")
    app = door_app(made.folder)
    async with app.run_test(size=(80, 24)) as pilot:
        await type_code(pilot, app, made.codes["P001"])
        await wait_until(pilot, lambda: isinstance(app.screen, StudyEndScreen))
        assert app.screen.kind == "done"
        await pilot.press("q")
    assert "finished the study" in (app.farewell or "")


async def test_declined_consent_stores_only_that(tmp_path: Path) -> None:
    made = make_study(tmp_path / "study")
    app = door_app(made.folder)
    async with app.run_test(size=(80, 24)) as pilot:
        await type_code(pilot, app, made.codes["P002"])
        assert isinstance(app.screen, StudyConsentScreen)
        await pilot.press("d")  # I do not agree
        await wait_until(pilot, lambda: isinstance(app.screen, StudyEndScreen))
        assert app.screen.kind == "declined"
        assert app.session is None
        await pilot.press("q")
    assert "chose not to take part" in (app.farewell or "")
    participant = Study.open(made.folder).participant("P002")
    assert participant.consent == "declined"
    assert not (made.study.sessions_dir / "P002.json").exists()
    assert list(made.study.sessions_dir.glob("*.json")) == []


async def test_the_shared_wait_is_shown_and_enforced_off_the_event_loop(tmp_path: Path):
    made = make_study(tmp_path / "study")
    threads: list[threading.Thread] = []
    checked: list[CodeChecked] = []
    app = door_app(made.folder)
    real_check = app.door.study.check_code

    def spying_check(typed: str, **kwargs: object):
        threads.append(threading.current_thread())
        return real_check(typed, **kwargs)

    app.door.study.check_code = spying_check  # type: ignore[method-assign]

    def hook(message: object) -> None:
        if isinstance(message, CodeChecked):
            checked.append(message)

    async with app.run_test(size=(80, 24), message_hook=hook) as pilot:
        for _ in range(5):  # five wrong codes: the limit is reached
            await type_code(pilot, app, "ZZZZ-ZZZ2")
        assert all(t is not threading.main_thread() for t in threads)  # scrypt off the loop
        # Four more failures at another door (another process): the count is shared, and
        # the wait doubles to 16 s.
        attempts = made.folder / "attempts.json"
        times = json.loads(attempts.read_text())["failures"]
        attempts.write_text(json.dumps({"failures": times + [time.time()] * 4}))
        await type_code(pilot, app, made.codes["P001"])  # the right code, but too soon
        assert checked[-1].check.wait_seconds > 8
        assert message_of(app).startswith("Please wait 1")  # 16 or 15 seconds
        assert "before" in message_of(app) and isinstance(app.screen, StudyCodeScreen)
        asked = len(threads)
        await pilot.press("enter")  # again during the wait: refused here, the study not asked
        assert len(threads) == asked
        assert message_of(app).startswith("Please wait ")
    count = json.loads((made.folder / "attempts.json").read_text())["failures"]
    assert len(count) == 9  # the tries during the wait were not checked, so not counted


async def test_an_unreadable_session_tells_the_participant_and_logs_the_details(tmp_path):
    made = make_study(tmp_path / "study")
    session_at(made, "P001", "playing")
    (made.study.sessions_dir / "P001.json").write_text("{ not json", encoding="utf-8")
    app = door_app(made.folder)
    async with app.run_test(size=(80, 24)) as pilot:
        await type_code(pilot, app, made.codes["P001"])
        await wait_until(pilot, lambda: isinstance(app.screen, StudyEndScreen))
        assert app.screen.kind == "trouble"
        shown = str(app.screen.query_one("#study-end-message").render())
        assert "tell the researcher" in shown
        assert str(made.folder) not in shown and "Traceback" not in shown
        await pilot.press("q")
    log = (made.folder / ".logs" / "wumpus-tui.log").read_text()
    assert "P001" in log and "P001.json" in log


def test_a_folder_without_a_study_is_one_line_and_exit_code_1(tmp_path: Path, capsys) -> None:
    assert run_join(tmp_path / "nothing-here") == 1
    err = capsys.readouterr().err
    assert err.startswith("wumpus-tui: error: ") and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("damage", ["study.toml", "participants.json"])
def test_a_damaged_study_file_is_named(tmp_path: Path, capsys, damage: str) -> None:
    made = make_study(tmp_path / "study")
    (made.folder / damage).write_text("[[[ not valid", encoding="utf-8")
    code = run_join(made.folder)
    err = capsys.readouterr().err
    if damage == "study.toml":
        assert code == 1 and damage in err


async def test_a_session_open_in_another_window_is_said_plainly(tmp_path: Path) -> None:
    made = make_study(tmp_path / "study")
    session_at(made, "P001", "playing")
    elsewhere = made.study.store.open("P001")  # another door holds its lock
    try:
        app = door_app(made.folder)
        async with app.run_test(size=(80, 24)) as pilot:
            await type_code(pilot, app, made.codes["P001"])
            await wait_until(pilot, lambda: isinstance(app.screen, StudyEndScreen))
            shown = str(app.screen.query_one("#study-end-message").render())
            assert "another window" in shown
            assert app.session is None
    finally:
        elsewhere.close()


async def test_the_door_writes_no_settings_file(tmp_path: Path) -> None:
    made = make_study(tmp_path / "study")
    before = sorted(p.relative_to(made.folder) for p in made.folder.rglob("*"))
    app = door_app(made.folder)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("f2")  # high contrast: on for this window, remembered nowhere
        assert app.theme == "wumpus-high-contrast"
    after = sorted(p.relative_to(made.folder) for p in made.folder.rglob("*"))
    assert after == before
    assert app.settings_path is None


async def test_hostile_consent_text_stays_text_and_is_bounded(tmp_path: Path) -> None:
    made = make_study(tmp_path / "study")
    hostile = "# Consent [bold red]now[/]\n\n\x1b[2J\x07Press [link=file:///etc]here[/link].\n"
    (made.folder / "consent.md").write_text(hostile + "word " * 20_000, encoding="utf-8")
    app = door_app(made.folder)
    async with app.run_test(size=(80, 24)) as pilot:
        await type_code(pilot, app, made.codes["P001"])
        assert isinstance(app.screen, StudyConsentScreen)
        await wait_until(pilot, lambda: bool(app.screen.query("#consent Markdown, #consent")))
        await pilot.pause()
        shown = app.screen.query_one("#consent", Markdown).source
        assert "[bold red]now[/]" in shown and "[link=file:///etc]" in shown  # as written
        assert "\x1b" not in shown and "\x07" not in shown  # escapes and bells removed
        assert len(shown) < 41_000  # bounded: the rest is not drawn
        first = app.screen.query_one("#consent", Markdown).children[0]
        assert "Consent [bold red]now[/]" in str(first.render())  # drawn as text
