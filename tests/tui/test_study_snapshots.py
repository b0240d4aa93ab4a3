"""Snapshot tests of the study's door at 80x24: the code screen (after a wrong code), the
consent screen (the template, a title with brackets shown as text) and the done screen.
Nothing random is on screen: codes are typed into a password field and never shown."""

from __future__ import annotations

from pathlib import Path

from tests.tui.conftest import wait_until
from tests.tui.study_fixtures import door_app, make_study, session_at
from tests.tui.test_snapshots import no_blink
from wumpus_tui.screens.study_code import StudyCodeScreen
from wumpus_tui.screens.study_consent import StudyConsentScreen
from wumpus_tui.screens.study_end import StudyEndScreen

HOSTILE_TITLE = "Teaching study [bold]2025[/bold] \x1b[31m"
"""A title with markup and an escape: it must show as text (the escape removed)."""


async def _typed(pilot, code: str) -> None:
    """Type `code`, press Enter and wait for the study's answer."""
    await pilot.pause()  # the field has the focus (a key before it would be lost)
    screen = pilot.app.screen
    await pilot.press(*code, "enter")
    await wait_until(pilot, lambda: not getattr(screen, "checking", False))
    door = ("study-code", "study-enter", "study-consent")
    workers = pilot.app.workers
    await wait_until(pilot, lambda: not any(w.group in door and not w.is_finished for w in workers))
    await no_blink(pilot)


def test_code_screen_after_a_wrong_code(snap_compare, tmp_path: Path) -> None:
    made = make_study(tmp_path / "study", title=HOSTILE_TITLE)
    app = door_app(made.folder)

    async def wrong_code(pilot) -> None:
        assert isinstance(pilot.app.screen, StudyCodeScreen)
        await _typed(pilot, "ZZZZ-ZZZ2")  # a wrong code: the same words for everyone
        await pilot.press(*"abcd")  # four characters typed: four dots, never the letters

    assert snap_compare(app, run_before=wrong_code, terminal_size=(80, 24))


def test_consent_screen(snap_compare, tmp_path: Path) -> None:
    made = make_study(tmp_path / "study", title=HOSTILE_TITLE)
    app = door_app(made.folder)

    async def right_code(pilot) -> None:
        await _typed(pilot, made.codes["P001"])  # the consent comes first
        await wait_until(pilot, lambda: isinstance(pilot.app.screen, StudyConsentScreen))
        await pilot.pause()

    assert snap_compare(app, run_before=right_code, terminal_size=(80, 24))


def test_done_screen(snap_compare, tmp_path: Path) -> None:
    made = make_study(tmp_path / "study")
    session_at(made, "P001", "done")
    app = door_app(made.folder)

    async def right_code(pilot) -> None:
        await _typed(pilot, made.codes["P001"])  # finished before: the done screen
        await wait_until(pilot, lambda: isinstance(pilot.app.screen, StudyEndScreen))
        await pilot.pause()

    assert snap_compare(app, run_before=right_code, terminal_size=(80, 24))
