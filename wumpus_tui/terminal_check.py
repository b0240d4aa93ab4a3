"""Whether the terminal can show the app at all, decided before anything is written to it.

Why: a terminal that calls itself `dumb` (Emacs' shell buffer, some CI logs, a serial line, an
SSH client with no terminal type) cannot move the cursor or switch screens, and Textual would
fill it with escape sequences nobody can read, and no key would work. Such a terminal gets one
plain line instead, saying why and what to do, and the exit code `TERMINAL_REFUSED_EXIT_CODE`;
nothing is changed. A terminal that only misreports itself can be told so, by the person
(`TERM=xterm-256color wumpus-tui`) or once for an SSH account (`SetEnv
WUMPUS_TUI_ASSUME_TERMINAL=1` in its `Match` block), and the app then starts as usual. The
command-line tools that print text (`sessions`, `experiment`, `export`, `study status`...)
never ask: they work on any terminal. Nor does an app given another driver than the
terminal's (`TEXTUAL_DRIVER`: textual-serve's browser page), whatever `TERM` says there.
"""

from __future__ import annotations

import os
from collections.abc import Mapping

TERMINAL_REFUSED_EXIT_CODE = 2
"""The exit code when the terminal cannot show the app (nothing was started or changed)."""

ASSUME_TERMINAL_VARIABLE = "WUMPUS_TUI_ASSUME_TERMINAL"
"""Set to 1 to start the app whatever `TERM` says (a terminal that misreports itself)."""

CANNOT_SHOW = ("dumb",)
"""Terminal types that cannot show a full-screen app."""


def terminal_refusal(environ: Mapping[str, str] | None = None) -> str | None:
    """The plain message for a terminal that cannot show the app, or None when it can.

    Plain ASCII, no escape sequence, one paragraph: it is meant to be readable on exactly
    the terminal that cannot show anything else.
    """
    env = os.environ if environ is None else environ
    if env.get("TEXTUAL_DRIVER"):  # drawn elsewhere (a browser), not on this terminal
        return None
    term = env.get("TERM", "").strip().lower()
    if term not in CANNOT_SHOW or env.get(ASSUME_TERMINAL_VARIABLE, "").strip() == "1":
        return None
    return (
        f"wumpus-tui: this terminal says it cannot show full-screen programs (TERM={term}), "
        "so the app did not start; nothing was changed. Open it in a terminal window "
        "(for example GNOME Terminal, macOS Terminal, Windows Terminal or PuTTY). If this "
        "terminal can show colours and move the cursor, say so: run it as "
        f"TERM=xterm-256color wumpus-tui, or set {ASSUME_TERMINAL_VARIABLE}=1 (for an SSH "
        "account: SetEnv in its Match block)."
    )
