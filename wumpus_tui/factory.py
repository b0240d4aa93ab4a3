"""How the App is built: `AppOptions` (what tests and benchmarks inject), `make_app` and
`run_app` (the CLI's entry point), the example sessions' folder and the settings file's place.

Why a factory apart from the App (posting's `make_posting`): tests pass fixture folders and
fakes in through one typed set of options, and `app.py` keeps to the App. This module imports
`app.py`, never the other way round.
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from wumpus_tui.app import WumpusApp
from wumpus_tui.terminal_check import TERMINAL_REFUSED_EXIT_CODE, terminal_refusal
from wumpus_tui.theme import SETTINGS_FILE_NAME

if TYPE_CHECKING:
    from engine.explanation import ExplainerSettings
    from engine.session import SessionStore
    from wumpus_tui.pipeline import RoundRunner
    from wumpus_tui.study_door import StudyDoor

EXAMPLES_DIR = Path(__file__).resolve().parents[1] / "sessions"
"""The repository's example sessions (present in a source checkout)."""


def now_iso() -> str:
    """The current UTC time (ISO 8601), imported lazily from the engine."""
    from engine.demonstrations import now_iso as engine_now

    return engine_now()


@dataclass(frozen=True)
class AppOptions:
    """What `make_app` and `WumpusApp` accept besides the sessions folder (written once here).

    Tests and benchmarks inject fakes through these; the CLI only sets the explainer,
    `session` and `handle_signals`.
    """

    explainer_settings: ExplainerSettings | None = None
    """`ExplainerSettings` from the environment; None reads it when a round explains."""
    seed: int = 0
    """Seed of the demonstration worlds."""
    clock: Callable[[], str] = now_iso
    """Returns the current ISO 8601 time (tests fix it)."""
    round_runner: RoundRunner | None = None
    """The round pipeline (None: the engine's)."""
    examples_dir: Path | None = EXAMPLES_DIR
    """Folder of example sessions listed on the home screen."""
    settings_path: Path | None = None
    """The UI settings file (theme); `make_app` picks a default."""
    session: str | Path | None = None
    """A session to open at start (`--session`)."""
    handle_signals: bool = False
    """Install the SIGHUP handler (the real terminal app)."""
    on_ready: Callable[[WumpusApp], None] | None = None
    """Called once the first frame is up (tests, benchmarks)."""
    replay_autoplay: bool = True
    """The replay plays at once (tests start it paused)."""
    warm_up: bool = True
    """Import the training stack in a thread after the first frame."""
    store: SessionStore | None = None
    """The sessions store (None: one on the sessions folder; tests inject failing storage)."""
    door: StudyDoor | None = None
    """A study participant's door (`study join`): the code, the consent and their own
    session, nothing else (no home, no settings file). None: the ordinary app."""


def default_settings_path(folder: Path | None) -> Path:
    """Where the UI settings live: the sessions folder if given, else the user config dir."""
    if folder is not None:
        return folder / SETTINGS_FILE_NAME
    from platformdirs import user_config_dir

    return Path(user_config_dir("wumpus-tui", appauthor=False)) / "settings.json"


def make_app(
    sessions_dir: Path | str | None,
    explainer_settings: ExplainerSettings | None = None,
    seed: int = 0,
    clock: Callable[[], str] | None = None,
    **options: Any,
) -> WumpusApp:
    """Build the app with its sessions folder, explainer, seed and clock (tests inject fakes).

    `options` are the other fields of `AppOptions`. The settings file defaults to a hidden
    file in the sessions folder (so a test's temporary folder isolates it too), or the user
    config dir when no folder is given. `warm_up` imports the training stack in a thread once
    the first frame is up, so that the one-off cost of loading torch (its libraries hold the
    GIL for ~0.4 s) is paid on the home screen, not while a round trains.
    """
    folder = Path(sessions_dir).expanduser() if sessions_dir is not None else None
    if options.get("settings_path") is None and options.get("door") is None:
        options["settings_path"] = default_settings_path(folder)
    fields = AppOptions(explainer_settings=explainer_settings, seed=seed, **options)
    if clock is not None:
        fields = dataclasses.replace(fields, clock=clock)
    return WumpusApp(folder, fields)


def run_app(
    sessions_dir: Path | None, session: str | None, explainer_settings: ExplainerSettings | None
) -> int:
    """Run the TUI until the user quits; the CLI's entry point. Returns the exit code.

    `session` is a `--session ID|PATH` the CLI has already checked; it is opened at once.
    """
    from engine.session import SessionStore

    reference: Path | None = None
    if session is not None:
        reference = SessionStore(sessions_dir).resolve(session)
    refusal = terminal_refusal()
    if refusal is not None:
        print(refusal, file=sys.stderr)
        return TERMINAL_REFUSED_EXIT_CODE
    app = make_app(sessions_dir, explainer_settings, session=reference, handle_signals=True)
    result = app.run()
    # A crash (an exception the app could not handle) sets return_code 1 and returns None.
    code = app.return_code or int(result or 0)
    if code == 0 and app.farewell:
        import shutil
        import textwrap

        width = max(40, min(shutil.get_terminal_size().columns, 100) - 1)
        print("\n".join(textwrap.fill(line, width) for line in app.farewell.splitlines()))
    return end_process_after(app, code)


def end_process_after(app: WumpusApp, code: int) -> int:
    """`code`, or the process ends here with it when waiting longer would only keep it alive.

    After a signal (the terminal gone, SIGTERM) or with a round's thread that did not stop in
    time, the session is saved and its lock released, and nothing is left to do: the
    interpreter's own shutdown (torch's modules, about a second) would keep a process with no
    terminal alive past the second a hangup allows. Output is flushed first. Other exits
    return `code` to the caller as usual. Every door that runs the app (`study join` too)
    ends through this.
    """
    if not (app.exits.left_unasked or app.rounds.thread_alive):
        return code
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    os._exit(code)
