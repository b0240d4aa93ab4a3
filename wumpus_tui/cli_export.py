"""`wumpus-tui export`: a sessions folder → rounds, demonstrations and interview tables
(CSV or Parquet, typed by `schema.json`), or per session a `.npz` for the imitation library.

Apart from `cli_commands.py` so that the command's few lines stay on their own; the work is
`engine.session.export` (and `export_imitation`), usable from a notebook as well. Unreadable
files are named on stderr and skipped: the export of the rest still succeeds (exit code 0);
an existing export is replaced only with `--force`.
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
        "interview (one row per answer), each in its own folder (DIR/rounds/rounds.csv), with "
        "DIR/schema.json giving every column's type. --format imitation writes instead "
        "DIR/imitation/<session>.npz: the tabular model and the games as state ids, for the "
        "imitation library. Unreadable files are listed and skipped.",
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
        choices=("csv", "parquet", "imitation"),
        default="csv",
        help="csv (default), parquet (needs pyarrow: pip install 'wumpus-tui[parquet]') or "
        "imitation (.npz per session)",
    )
    export.add_argument(
        "--force",
        action="store_true",
        help="replace an export already in DIR (without it, an existing export is refused)",
    )
    return export


def run_export_command(args: argparse.Namespace) -> int:
    """Export the folder; print what was written on stdout, what was skipped on stderr."""
    from engine.session import SessionStore
    from engine.session.errors import printable

    folder = SessionStore(getattr(args, "sessions_dir", None)).folder
    if args.format == "imitation":
        from engine.session.export_imitation import imitation_export, write_imitation

        export = imitation_export(folder)
        _print_skipped(export.skipped)
        written = write_imitation(export, args.out, force=args.force)
        counts = {f"{key}.npz": len(arrays["obs"]) for key, arrays in export.arrays.items()}
        sessions, skipped, unit = len(export.arrays), export.skipped, "games"
    else:
        from engine.session.export import study_tables, write_tables

        tables = study_tables(folder)
        _print_skipped(tables.skipped)
        written = write_tables(tables, args.out, args.format, force=args.force)
        counts = {f"{name}.{args.format}": len(tables.table(name)) for name in _TABLES}
        sessions, skipped, unit = tables.sessions, tables.skipped, "rows"
    print(
        f"Exported {sessions} sessions from {printable(str(folder))}"
        + (f" ({len(skipped)} unreadable skipped)" if skipped else "")
        + ":"
    )
    for path in written:
        count = counts.get(path.name)
        suffix = f"  ({count} {unit})" if count is not None else ""
        print(f"  {printable(str(path))}{suffix}")
    return 0


_TABLES = ("rounds", "demonstrations", "interview")


def _print_skipped(skipped: list[tuple[Path, str]]) -> None:
    """Name each skipped file and why, on stderr (printable: names come from the folder)."""
    from engine.session.errors import printable

    for path, reason in skipped:
        print(f"skipped {printable(path.name)}: {printable(reason)}", file=sys.stderr)
