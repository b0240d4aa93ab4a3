"""What the App is built with: `AppOptions` (what tests and benchmarks inject), the clock,
the settings file's place, and the size classes the layout follows.

Apart from `app.py` so the App's file keeps to its one job (and under 400 lines).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from wumpus_tui.theme import SETTINGS_FILE_NAME

if TYPE_CHECKING:
    from engine.session import SessionStore
    from wumpus_tui.app import WumpusApp
    from wumpus_tui.pipeline import RoundRunner

EXAMPLES_DIR = Path(__file__).resolve().parents[1] / "sessions"
"""The repository's example sessions (present in a source checkout)."""


@dataclass(frozen=True)
class AppOptions:
    """What `make_app` and `WumpusApp` accept besides the sessions folder (written once here).

    Tests and benchmarks inject fakes through these; the CLI only sets the explainer,
    `session` and `handle_signals`.
    """

    explainer_settings: Any = None
    """`ExplainerSettings` from the environment; None reads it when a round explains."""
    seed: int = 0
    """Seed of the demonstration worlds."""
    clock: Callable[[], str] | None = None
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


def size_class(width: int, height: int) -> str:
    """'small' below 80x24, 'large' from 110x36 (room for a bigger grid), else 'normal'."""
    if width < 80 or height < 24:
        return "small"
    if width >= 110 and height >= 36:
        return "large"
    return "normal"


def now_iso() -> str:
    """The current UTC time (ISO 8601), imported lazily from the engine."""
    from engine.demonstrations import now_iso as engine_now

    return engine_now()


def default_settings_path(folder: Path | None) -> Path:
    """Where the UI settings live: the sessions folder if given, else the user config dir."""
    if folder is not None:
        return folder / SETTINGS_FILE_NAME
    from platformdirs import user_config_dir

    return Path(user_config_dir("wumpus-tui", appauthor=False)) / "settings.json"
