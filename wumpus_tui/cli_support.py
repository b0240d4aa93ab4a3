"""What the CLI's parser (`cli.py`) and its commands (`cli_commands.py`) share.

The usage error, the program's version and the explainer settings live here so that the
commands never import the parser's module (no import cycle between the two). Like `cli.py`
it imports no engine up front: `--help` and `--version` must answer at once.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from engine.explanation import ExplainerSettings


class UsageError(Exception):
    """A bad combination of arguments found after parsing (exit code 2)."""


def package_version() -> str:
    """The installed package's version, without importing the engine."""
    try:
        from importlib.metadata import version

        return version("wumpus-tui")
    except Exception:  # not installed (a bare checkout): fall back to the source
        return "0.1.0"


def explainer_settings(choice: str | None) -> ExplainerSettings:
    """The explainer settings from the environment, with a command-line choice on top.

    Decided by `engine.explanation.resolve_explainer_settings`, as in the app and the
    experiment: a choice wins over WUMPUS_TUI_EXPLAINER, even a malformed one.
    """
    from engine.explanation import resolve_explainer_settings

    return resolve_explainer_settings(choice, os.environ)
