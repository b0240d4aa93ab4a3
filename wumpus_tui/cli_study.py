"""`wumpus-tui study ...` (DESIGN §15): the researcher's commands and the participants' doors.

The parser only (argparse, no engine: `--help` answers at once); `cli_study_commands.py`
does the work of `new`, `add`, `status`, `simulate` and `report`. `join` (the terminal
door) and `serve` (the browser door) call `wumpus_tui.study_door.run_join` and
`wumpus_tui.study_serve.run_serve`, imported when they run.
"""

from __future__ import annotations

import argparse
from pathlib import Path

CONDITIONS = ("explained", "shap-only", "none")
EXPLAINERS = ("offline", "gemini", "openai")
PEOPLE = ("hesitant", "clumsy", "careless", "mixed")


def _folder(text: str) -> Path:
    """A study folder given on the command line (an empty name is refused)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("needs a folder name")
    return Path(text)


def _count(text: str) -> int:
    """A whole number of 1 or more."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be 1 or more, got {value}")
    return value


def _natural(text: str) -> int:
    """A whole number of 0 or more."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be 0 or more, got {value}")
    return value


def add_study_parser(commands: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """The `study` subcommand and its own subcommands."""
    study = commands.add_parser(
        "study",
        help="run a user study: a folder of settings, participants with codes, their sessions",
        description="A study is one folder: study.toml (settings), consent.md, "
        "participants.json (ids, conditions, hashed codes) and sessions/. Make it with "
        "'study new', add participants with 'study add', let them in with 'study join' "
        "(or 'study serve'), follow them with 'study status', and write the results with "
        "'study report'. 'study simulate' pilots it with simulated participants.",
    )
    actions = study.add_subparsers(dest="study_command", metavar="ACTION", required=True)

    new = actions.add_parser(
        "new",
        help="make a study folder",
        description="Write study.toml, a consent.md template to edit, participants.json and "
        "sessions/ into DIR (made if missing; a folder that holds a study is refused).",
    )
    new.add_argument("folder", type=_folder, metavar="DIR")
    new.add_argument("--title", default="Wumpus TUI study", metavar="T", help="the study's title")
    new.add_argument(
        "--conditions",
        nargs="+",
        choices=CONDITIONS,
        default=list(CONDITIONS),
        metavar="C",
        help="the conditions compared (default: explained shap-only none)",
    )
    new.add_argument("--slip", type=float, default=0.0, metavar="S", help="slip (default: 0)")
    new.add_argument("--map", default="4x4", metavar="M", help="map: 4x4 (default), 8x8, NxN")
    new.add_argument(
        "--explainer", choices=EXPLAINERS, default="offline", help="explainer (default: offline)"
    )
    new.add_argument(
        "--max-rounds",
        type=_natural,
        default=2,
        metavar="N",
        help="corrective rounds after round 0 (default: 2)",
    )
    new.add_argument(
        "--seed", type=_natural, default=0, metavar="S", help="assignment seed (default: 0)"
    )

    add = actions.add_parser(
        "add",
        help="add participants and print their codes, once",
        description="Add N participants (P001, P002, ...) in balanced blocks of the "
        "conditions, or all in --condition; print each one's id, condition and code. The codes "
        "are not stored (only a salted hash is): write them down now.",
    )
    add.add_argument("folder", type=_folder, metavar="DIR")
    add.add_argument("--participants", type=_count, required=True, metavar="N")
    add.add_argument("--condition", choices=CONDITIONS, help="put them all in this condition")
    add.add_argument(
        "--json",
        action="store_true",
        help='print {"participants": [{"id", "condition", "code"}, ...]}',
    )

    join = actions.add_parser(
        "join",
        help="the participant's door in this terminal (code, consent, their session)",
        description="Ask for a participant's code, show consent.md, then open their own "
        "session and nothing else. What an SSH account runs as its ForceCommand.",
    )
    join.add_argument("folder", type=_folder, metavar="DIR")

    serve = actions.add_parser(
        "serve",
        help="the participant's door in a web browser",
        description="Serve 'study join' in a web browser (each tab its own process).",
    )
    serve.add_argument("folder", type=_folder, metavar="DIR")
    serve.add_argument("--host", default="127.0.0.1", help="address (default: 127.0.0.1)")
    serve.add_argument("--port", type=int, default=8000, help="port (default: 8000)")
    serve.add_argument(
        "--max-participants",
        type=_count,
        default=8,
        metavar="N",
        help="most tabs open at once (default: 8)",
    )

    status = actions.add_parser(
        "status",
        help="where every participant stands",
        description="Per participant: condition, stage (not started, declined, round k, "
        "done, unreadable), games, the agent's last win rate, rated, interview, last seen.",
    )
    status.add_argument("folder", type=_folder, metavar="DIR")
    status.add_argument("--json", action="store_true", help='print {"participants": [...]}')

    simulate = actions.add_parser(
        "simulate",
        help="pilot the study with simulated participants",
        description="Add N simulated participants and run each one's whole visit through "
        "the study's own steps (code, consent, their session, games, training, ratings, "
        "closing questions), in parallel processes. Then try 'study report'.",
    )
    simulate.add_argument("folder", type=_folder, metavar="DIR")
    simulate.add_argument("--participants", type=_count, required=True, metavar="N")
    simulate.add_argument(
        "--people",
        choices=PEOPLE,
        default="mixed",
        help="how they play: hesitant, clumsy, careless, or mixed (default)",
    )
    simulate.add_argument("--seed", type=_natural, default=0, metavar="S", help="(default: 0)")
    simulate.add_argument(
        "--workers", type=_count, default=2, metavar="N", help="parallel processes (default: 2)"
    )

    report = actions.add_parser(
        "report",
        help="write the study's report (markdown, PNG figures, CSV tables)",
        description="Write OUT/report.md with its figures, OUT/report.json with its numbers "
        "and the export's tables in OUT/tables. Works on a study in progress.",
    )
    report.add_argument("folder", type=_folder, metavar="DIR")
    report.add_argument("--out", type=Path, required=True, metavar="OUT")
    return study


def run_study_command(args: argparse.Namespace) -> int:
    """Run `study <action>`; the exit code."""
    action = args.study_command
    if action == "join":
        from wumpus_tui.study_door import run_join

        return run_join(args.folder)
    if action == "serve":
        from wumpus_tui.study_serve import run_serve

        return run_serve(args.folder, args.host, args.port, args.max_participants)
    from wumpus_tui import cli_study_commands

    command = {
        "new": cli_study_commands.run_new,
        "add": cli_study_commands.run_add,
        "status": cli_study_commands.run_status,
        "simulate": cli_study_commands.run_simulate,
        "report": cli_study_commands.run_report,
    }[action]
    return command(args)
