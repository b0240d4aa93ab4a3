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
        """Read the settings file; a missing or damaged file gives the defaults (never an error).

        The session files' rules (issue 12): a regular file only (a FIFO froze the app), never
        through a symlink, at most `MAX_SETTINGS_FILE_BYTES` (a link to /dev/zero raised
        MemoryError).
        """
        if path is None:
            return cls()
        from engine.file_limits import MAX_SETTINGS_FILE_BYTES, read_limited

        try:
            raw = read_limited(path, MAX_SETTINGS_FILE_BYTES, follow_links=False)
            data = json.loads(raw.decode("utf-8"))
        except (OSError, ValueError, RecursionError):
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
        """Write the settings atomically; failures are ignored (a preference is not precious).

        The temporary file is opened as the sessions' are (issue 12: a planted symlink in its
        place overwrote the link's target; a FIFO blocked): no link followed, no blocking.
        """
        if path is None:
            return
        from engine.file_limits import open_for_writing, write_all

        with contextlib.suppress(OSError):
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_name(path.name + ".tmp")
            fd = open_for_writing(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
            try:
                write_all(fd, (json.dumps(asdict(self)) + "\n").encode("utf-8"))
                os.fsync(fd)
            finally:
                os.close(fd)
            os.replace(tmp, path)
