"""`wumpus-tui study ...`: the study's commands (DESIGN §15). argparse only at import.

Minimal registration by the doors branch (issue 26): `join` (the terminal and SSH door) and
`serve` (the browser door); study-engine's `new`, `add`, `status`, `simulate` and `report`
belong here too.
"""

from __future__ import annotations

import argparse
from pathlib import Path


def _folder(text: str) -> Path:
    """A study folder given on the command line; an empty one is refused."""
    if not text.strip():
        raise argparse.ArgumentTypeError("needs a folder name")
    return Path(text)


def add_study_parser(commands: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register `study` and its subcommands on the CLI's subparsers."""
    study = commands.add_parser(
        "study",
        help="run a user study: participants with codes reach their own session",
        description="A study folder: participants with codes, balanced conditions, the doors.",
    )
    doors = study.add_subparsers(dest="study_command", metavar="COMMAND", required=True)
    join = doors.add_parser(
        "join",
        help="the participant's door in this terminal (what an SSH account runs)",
        description="Ask for a participant's code, then the consent, then their own session.",
    )
    join.add_argument("folder", type=_folder, metavar="DIR", help="the study folder")
    serve = doors.add_parser(
        "serve",
        help="the participant's door in a web browser",
        description="Serve `study join` in web pages (textual-serve): each tab runs its own.",
    )
    serve.add_argument("folder", type=_folder, metavar="DIR", help="the study folder")
    serve.add_argument(
        "--host", default="127.0.0.1", help="address to listen on (default: 127.0.0.1)"
    )
    serve.add_argument("--port", type=int, default=8000, help="port (default: 8000)")
    serve.add_argument(
        "--max-participants",
        type=int,
        default=8,
        metavar="N",
        help="open tabs at once; past it a new tab is asked to come back (default: 8)",
    )
    return study


def run_study_command(args: argparse.Namespace) -> int:
    """Run the `study` subcommand in `args`; the exit code."""
    if args.study_command == "join":
        from wumpus_tui.study_door import run_join

        return run_join(args.folder)
    if args.study_command == "serve":
        from wumpus_tui.study_serve import run_serve

        return run_serve(args.folder, args.host, args.port, args.max_participants)
    raise ValueError(f"unknown study command {args.study_command!r}")
