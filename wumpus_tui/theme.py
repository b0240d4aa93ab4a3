"""The app's themes (a high-contrast one) and the small settings file that remembers the choice.

Textual ships no high-contrast theme; older adults on dim SSH terminals need one, and the
choice must survive a restart, so it is stored next to the sessions (a hidden file that the
session listing skips).
"""

from __future__ import annotations

import contextlib
import json
import os
from dataclasses import asdict, dataclass
from pathlib import Path

from textual.theme import Theme

DEFAULT_THEME = "textual-dark"
HIGH_CONTRAST_THEME = "wumpus-high-contrast"
SETTINGS_FILE_NAME = ".wumpus-tui-settings.json"
"""Hidden, so `SessionStore.list()` (which skips dot files) never reads it as a session."""

HIGH_CONTRAST = Theme(
    name=HIGH_CONTRAST_THEME,
    primary="#ffff00",
    secondary="#00ffff",
    accent="#ffff00",
    warning="#ffaa00",
    error="#ff5555",
    success="#00ff00",
    foreground="#ffffff",
    background="#000000",
    surface="#000000",
    panel="#1a1a1a",
    boost="#333333",
    dark=True,
    luminosity_spread=0.0,
    text_alpha=1.0,
    variables={
        "footer-key-foreground": "#ffff00",
        "footer-description-foreground": "#ffffff",
        "block-cursor-foreground": "#000000",
        "block-cursor-background": "#ffff00",
        "input-selection-background": "#ffff00 50%",
    },
)
"""Pure white on black with yellow accents: the highest contrast a terminal can show."""


@dataclass
class UISettings:
    """Preferences of the person at the keyboard (not of a session): theme, watch speed."""

    theme: str = DEFAULT_THEME
    """Name of the Textual theme in use."""
    replay_speed: float = 4.0
    """Steps a second the agent is watched at (issue 13: it reset every time)."""

    @classmethod
    def load(cls, path: Path | None) -> UISettings:
        """Read the settings file; a missing or damaged file gives the defaults (never an error)."""
        if path is None:
            return cls()
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return cls()
        if not isinstance(data, dict):
            return cls()
        theme = data.get("theme")
        speed = data.get("replay_speed")
        ok_speed = isinstance(speed, int | float) and not isinstance(speed, bool)
        return cls(
            theme=theme if theme in (DEFAULT_THEME, HIGH_CONTRAST_THEME) else DEFAULT_THEME,
            replay_speed=float(speed) if ok_speed and 0 < speed <= 100 else cls.replay_speed,
        )

    def save(self, path: Path | None) -> None:
        """Write the settings atomically; failures are ignored (a preference is not precious)."""
        if path is None:
            return
        with contextlib.suppress(OSError):
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_name(path.name + ".tmp")
            tmp.write_text(json.dumps(asdict(self)) + "\n", encoding="utf-8")
            os.replace(tmp, path)
