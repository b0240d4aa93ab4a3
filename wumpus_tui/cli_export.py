"""`wumpus-tui export`: a sessions folder → rounds, demonstrations and interview tables.

Apart from `cli_commands.py` so that the command's few lines stay on their own; the work is
`engine.session.export`, usable from a notebook as well. Unreadable files are named on
stderr and skipped: the export of the rest still succeeds (exit code 0).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

DEFAULT_OUT = Path("wumpus-export")


def add_export_parser(commands: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """The `export` subcommand's parser (its `--sessions-dir` is added by the caller)."""
    export = commands.add_parser(
        "export",
        help="write a study's sessions as tables (CSV or Parquet) for analysis",
        description="Read every session file of the sessions folder and write three tables: "
        "rounds (one row per session and round), demonstrations (one row per game) and "
        "interview (one row per answer). Unreadable files are listed and skipped.",
    )
    export.add_argument(
        "--out",
        type=Path,
        default=DEFAULT_OUT,
        metavar="DIR",
        help=f"folder to write the tables into (default: ./{DEFAULT_OUT})",
    )
    export.add_argument(
        "--format",
        choices=("csv", "parquet"),
        default="csv",
        help="csv (default) or parquet (needs pyarrow: pip install 'wumpus-tui[parquet]')",
    )
    return export


def run_export_command(args: argparse.Namespace) -> int:
    """Export the folder; print what was written on stdout, what was skipped on stderr."""
    from engine.session import SessionStore
    from engine.session.errors import printable
    from engine.session.export import study_tables, write_tables

    folder = SessionStore(getattr(args, "sessions_dir", None)).folder
    tables = study_tables(folder)
    written = write_tables(tables, args.out, args.format)
    for path, reason in tables.skipped:
        print(f"skipped {printable(path.name)}: {printable(reason)}", file=sys.stderr)
    counts = {
        "rounds": len(tables.rounds),
        "demonstrations": len(tables.demonstrations),
        "interview": len(tables.interview),
    }
    print(
        f"Exported {tables.sessions} sessions from {printable(str(folder))}"
        + (f" ({len(tables.skipped)} unreadable skipped)" if tables.skipped else "")
        + ":"
    )
    for path in written:
        print(f"  {printable(str(path))}  ({counts[path.stem]} rows)")
    return 0
