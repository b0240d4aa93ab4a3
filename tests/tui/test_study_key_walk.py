"""The participant can reach nothing but their own session: a walk over every key on every
screen the door leads to (DESIGN §15: no home screen, no new-session form, no examples, no
choice of condition, world, explainer or learner, no other session, no file dialog, no
command palette).

How: from each starting point (a participant's session saved at a phase, joined with the
code), every key of `KEYS` is pressed in turn on the screen reached; after each, no screen
outside `ALLOWED` may be on the stack, the open session must be the participant's own, and
no key of a forbidden action may be offered. A key that leads to another screen is followed
later (a breadth-first walk over screens), and the start is rebuilt from a fresh copy of
the study folder so the walk goes on where it was.
"""

from __future__ import annotations

import shutil
import string
import threading
from pathlib import Path

import pytest
from textual import events
from textual.app import App
from textual.command import CommandPalette
from textual.screen import Screen

from tests.tui.conftest import PATH_KEYS, wait_until
from tests.tui.fakes import fake_round_runner
from tests.tui.study_fixtures import door_app, make_study, session_at
from wumpus_tui.app import WumpusApp
from wumpus_tui.screens.confirm import ConfirmScreen
from wumpus_tui.screens.error import ErrorScreen
from wumpus_tui.screens.games import GamesScreen
from wumpus_tui.screens.help import HelpScreen
from wumpus_tui.screens.interview import InterviewScreen
from wumpus_tui.screens.notice import NoticeScreen
from wumpus_tui.screens.rating import RatingScreen
from wumpus_tui.screens.replay import ReplayScreen
from wumpus_tui.screens.study_code import StudyCodeScreen
from wumpus_tui.screens.study_consent import StudyConsentScreen
from wumpus_tui.screens.study_end import StudyEndScreen
from wumpus_tui.screens.study_session import StudyDemonstrationScreen, StudyResultsScreen
from wumpus_tui.screens.too_small import TooSmallScreen
from wumpus_tui.screens.training import TrainingScreen

ALLOWED = (
    StudyCodeScreen,
    StudyConsentScreen,
    StudyEndScreen,
    StudyDemonstrationScreen,
    StudyResultsScreen,
    TrainingScreen,
    InterviewScreen,
    GamesScreen,
    ReplayScreen,
    RatingScreen,
    HelpScreen,
    ConfirmScreen,
    NoticeScreen,
    ErrorScreen,
    TooSmallScreen,
)
"""Every screen a participant may see, by exact class (the ordinary demonstration and
results screens, which lead home, are not among them)."""

FORBIDDEN_ACTIONS = frozenset(
    {"home", "leave", "new_session", "focus_examples", "open", "command_palette", "change_theme"}
)
"""Actions that lead out of the participant's session; none may be offered."""

KEYS = (
    *string.ascii_lowercase,
    *string.digits,
    "question_mark",
    "space",
    "minus",
    "plus",
    "equals_sign",
    "left_square_bracket",
    "right_square_bracket",
    "slash",
    "up",
    "down",
    "left",
    "right",
    "home",
    "end",
    "pageup",
    "pagedown",
    "backspace",
    "delete",
    "tab",
    "shift+tab",
    *(f"f{n}" for n in range(1, 13)),
    *(f"ctrl+{c}" for c in string.ascii_lowercase if c not in "imq"),  # tab, enter; quit last
    "ctrl+backslash",
    "enter",
    "escape",
    "ctrl+q",
)
"""Every key a terminal sends that a binding could name (ctrl+i and ctrl+m are tab and
enter; no binding anywhere names a capital letter or other punctuation, which only types into
a text field). The keys that leave a screen come last, so each screen is walked before."""


def check_door(app: WumpusApp) -> None:
    """The participant's door holds: only allowed screens, only their session, no way out."""
    for screen in app.screen_stack:
        assert type(screen) in ALLOWED, f"{type(screen).__name__} reached in the door"
        assert not isinstance(screen, CommandPalette)
    session = app.session
    assert session is None or session.id == "P001", "another session was opened"
    assert app.workspace.store.folder == app.door.study.sessions_dir
    offered = {
        active.binding.action.rsplit(".", 1)[-1]
        for active in app.screen.active_bindings.values()
        if isinstance(active.node, Screen | App)  # a widget's "home" moves its cursor
    }
    assert not offered & FORBIDDEN_ACTIONS, (
        f"{type(app.screen).__name__} offers {offered & FORBIDDEN_ACTIONS}"
    )


STARTS = (
    ("code", ()),  # nothing typed yet
    ("fresh", ()),  # the code was right: the consent
    ("playing", ()),  # a game about to start
    ("playing", PATH_KEYS),  # a game just ended, its board still shown
    ("training", ()),
    ("results", ()),
    ("last-results", ()),
    ("interview", ()),
    ("done", ()),
)
"""Where walks start: the phase P001's session is saved at ('code': the code is not typed;
'fresh': consent not yet given), then keys pressed."""

EXPECTED = {
    "StudyCodeScreen",
    "StudyConsentScreen",
    "StudyDemonstrationScreen",
    "TrainingScreen",
    "StudyResultsScreen",
    "ReplayScreen",
    "RatingScreen",
    "GamesScreen",
    "HelpScreen",
    "InterviewScreen",
    "StudyEndScreen",
    "ConfirmScreen",
    "NoticeScreen",
}
"""Screens the walk must have pressed every key on."""


def stack_of(app: WumpusApp) -> tuple[str, ...]:
    """The screens on the stack, by class name."""
    return tuple(type(screen).__name__ for screen in app.screen_stack)


CHARACTERS = {
    "question_mark": "?",
    "space": " ",
    "minus": "-",
    "plus": "+",
    "equals_sign": "=",
    "left_square_bracket": "[",
    "right_square_bracket": "]",
    "slash": "/",
    "enter": "\r",
    "tab": "\t",
    "escape": "\x1b",
    "backspace": "\x7f",
    "ctrl+backslash": "\x1c",
}
"""The character a terminal sends with each named key (letters and digits are their own)."""


def key_event(key: str) -> events.Key:
    """The event a terminal's key press becomes (as `Pilot.press` makes it)."""
    if len(key) == 1:
        return events.Key(key, key)
    if key.startswith("ctrl+") and len(key) == 6:
        return events.Key(key, chr(ord(key[-1]) - ord("a") + 1))
    return events.Key(key, CHARACTERS.get(key))


async def press(pilot, app: WumpusApp, key: str) -> None:
    """Press `key` as `Pilot.press` does, without its wait for the whole process to idle
    (two 20 ms sleeps a key: the walk presses thousands): the screen's messages are
    processed, and if the key changed the stack or started a worker, everything settles."""
    before = stack_of(app)
    running = sum(not w.is_finished for w in app.workers)
    app.post_message(key_event(key))
    await pilot.pause(0)
    await pilot.pause(0)
    if stack_of(app) != before or sum(not w.is_finished for w in app.workers) != running:
        await pilot.pause()
        await settle(pilot, app)


async def settle(pilot, app: WumpusApp) -> None:
    """Let the door's checks (threads) and the screens they lead to finish."""
    busy = ("study-code", "study-enter", "study-consent")
    await wait_until(
        pilot, lambda: not any(w.group in busy and not w.is_finished for w in app.workers)
    )


@pytest.mark.slow  # about 1,400 keys on 14 screens: minutes on a loaded machine
async def test_every_key_on_every_reachable_screen_stays_in_the_participants_session(
    tmp_path: Path,
) -> None:
    templates: dict[str, tuple[Path, str]] = {}
    gate = threading.Event()  # training never finishes: the training screen stays to walk
    pending: dict[str, list[str]] = {}
    """Per screen class, the keys not yet pressed on it."""
    edges: dict[str, dict[str, str]] = {}
    """Per screen class, the keys seen to lead to another screen (and which)."""

    def way_on(here: str) -> str | None:
        """The first key of the shortest known path from `here` to a screen with keys left."""
        paths = [(here, None)]
        seen = {here}
        while paths:
            screen, first = paths.pop(0)
            if pending.get(screen, KEYS) and screen != here:
                return first
            for key, there in edges.get(screen, {}).items():
                if there not in seen:
                    seen.add(there)
                    paths.append((there, first or key))
        return None

    def template(phase: str) -> tuple[Path, str]:
        """A study folder with P001's session at `phase` (made once, copied per start)."""
        if phase not in templates:
            made = make_study(tmp_path / f"template-{phase}", max_rounds=1)
            if phase != "fresh":
                session_at(made, "P001", phase)
            templates[phase] = (made.folder, made.codes["P001"])
        return templates[phase]

    async def walk_from(run: int, phase: str, keys: tuple[str, ...]) -> None:
        """One app from a start: press, on whatever screen is on top, the next key not yet
        pressed there (or, when none is left, a key known to lead towards a screen that has
        some), until the app quits or no way on is known."""
        source, code = template("fresh" if phase == "code" else phase)
        folder = tmp_path / f"run-{run}"
        shutil.copytree(source, folder)
        runner = fake_round_runner(gate=gate) if phase == "training" else fake_round_runner()
        app = door_app(folder, round_runner=runner)
        async with app.run_test(size=(80, 24)) as pilot:
            if phase != "code":
                for key in (*code, "enter"):
                    await press(pilot, app, key)
                await wait_until(pilot, lambda: not isinstance(app.screen, StudyCodeScreen))
                await pilot.pause()
            for key in keys:
                await pilot.press(key)
                await settle(pilot, app)
            moves = 0  # keys pressed only to move on: a bounded number in a row
            while app.is_running and app.return_code is None and moves < 8:
                check_door(app)
                here = type(app.screen).__name__
                left = pending.setdefault(here, list(KEYS))
                new = bool(left)
                key = left.pop(0) if new else way_on(here)
                if key is None:
                    break
                moves = 0 if new else moves + 1
                learned[0] += new
                await press(pilot, app, key)
                if app.is_running and app.return_code is None:
                    check_door(app)
                    there = type(app.screen).__name__
                    if there != here and edges.setdefault(here, {}).get(key) != there:
                        edges[here][key] = there
                        learned[0] += 1

    def keys_left() -> int:
        return sum(len(left) for left in pending.values())

    learned = [0]  # keys pressed for the first time on a screen, and ways found
    fruitless: dict[int, int] = {}  # start → `learned` when it last taught nothing
    run = 0
    before = -1
    while before != keys_left():  # round after round over the starts, while keys get pressed
        before = keys_left()
        for number, (phase, keys) in enumerate(STARTS):
            if fruitless.get(number) == learned[0]:
                continue  # nothing was learned since it last led nowhere new
            run += 1
            was = learned[0]
            await walk_from(run, phase, keys)
            if learned[0] == was:
                fruitless[number] = learned[0]
    gate.set()
    walked = {name for name, left in pending.items() if not left}
    missing = EXPECTED - walked
    assert not missing, f"the walk did not press every key on {sorted(missing)}"
