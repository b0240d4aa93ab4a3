"""What the CLI's parser (`cli.py`) and its commands (`cli_commands.py`) share.

The usage error, the program's version and the explainer settings live here so that the
commands never import the parser's module (no import cycle between the two). Like `cli.py`
it imports no engine up front: `--help` and `--version` must answer at once.
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Callable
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


def add_cluster_arguments(parser: argparse.ArgumentParser) -> None:
    """`--cluster local|ray` and `--ray-address`, for every command that runs many sessions
    (`experiment`, `study simulate`, `study power`: DESIGN §16). Parsing imports no Ray."""
    parser.add_argument(
        "--cluster",
        choices=("local", "ray"),
        default="local",
        help="where sessions run: local (a process pool on this machine; default) or ray "
        "(Ray tasks: a local Ray of --workers CPUs, or the cluster at --ray-address; "
        "pip install 'wumpus-tui[cluster]')",
    )
    parser.add_argument(
        "--ray-address",
        metavar="ADDR",
        default=None,
        help="join a running Ray cluster (e.g. 10.0.0.5:6379; default: $RAY_ADDRESS, else a "
        "local Ray started for the run); with --cluster ray",
    )


def check_cluster_arguments(args: argparse.Namespace) -> None:
    """`--ray-address` goes with `--cluster ray` (a UsageError otherwise)."""
    if getattr(args, "ray_address", None) and getattr(args, "cluster", "local") != "ray":
        raise UsageError("--ray-address goes with --cluster ray")


def whole_number(least: int) -> Callable[[str], int]:
    """An argparse type: a whole number of at least `least`, refused in plain words."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be a whole number, got {text!r}") from None
        if value < least:
            raise argparse.ArgumentTypeError(f"must be {least} or more, got {value}")
        return value

    return parse
