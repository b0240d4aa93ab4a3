"""The `wumpus-tui` command (DESIGN §11): the TUI, the headless experiment, consistency, listing.

Only argparse is imported up front so that `--help` and `--version` answer at once; the engine,
torch and the Textual app load inside the command that needs them. Every error is one clear
line on stderr, never a traceback: exit code 2 for usage errors, 1 for failures.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
from collections.abc import Sequence
from pathlib import Path

# Shared with cli_commands.py; kept importable from here (`wumpus_tui.cli.UsageError`).
from wumpus_tui.cli_support import UsageError, explainer_settings
from wumpus_tui.cli_support import package_version as _version

PROG = "wumpus-tui"
CONDITIONS = ("explained", "shap-only", "none")
EXPLAINERS = ("offline", "gemini", "openai")


class Terminated(KeyboardInterrupt):
    """SIGTERM during a headless command: stopped like Ctrl+C (workers too), exit code 143."""


def _on_sigterm(signum: int, frame: object) -> None:
    """Turn SIGTERM into `Terminated`, so a killed experiment stops its workers and leaves
    no orphan processes (the default action would end only this process)."""
    raise Terminated()


SESSIONS_DIR_HELP = "the sessions folder (default: $WUMPUS_TUI_SESSIONS_DIR or the user data dir)"
EXPERIMENT_SESSIONS_DIR_HELP = (
    "write one session file per simulated session into DIR (default: none are written)"
)


def folder_argument(text: str) -> Path:
    """A folder given on the command line; an empty one is refused (Path('') means '.')."""
    if not text.strip():
        raise argparse.ArgumentTypeError("needs a folder name")
    return Path(text)


def _add_sessions_dir(
    parser: argparse.ArgumentParser, *, top: bool, help: str = SESSIONS_DIR_HELP
) -> None:
    """`--sessions-dir` on the main parser and on every subcommand (before or after it)."""
    parser.add_argument(
        "--sessions-dir",
        type=folder_argument,
        metavar="DIR",
        # On subcommands SUPPRESS keeps a value given before the subcommand.
        default=None if top else argparse.SUPPRESS,
        help=help,
    )


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of `wumpus-tui` (exactly the interface of DESIGN §11)."""
    parser = argparse.ArgumentParser(
        prog=PROG,
        description="Teach an agent Wumpus World by demonstration, and be told in plain "
        "words how to teach it better. Without a command: the terminal app.",
    )
    parser.add_argument("--version", action="version", version=f"{PROG} {_version()}")
    parser.add_argument(
        "--session", metavar="ID|PATH", help="open this session directly in the app"
    )
    _add_sessions_dir(parser, top=True)
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")

    exp = commands.add_parser(
        "experiment",
        help="run the corrective loop headless with simulated demonstrators",
        description="The corrective loop with simulated demonstrators: 15 naive "
        "demonstrations, round 0, then ROUNDS corrective rounds of 5 new + 10 sampled.",
    )
    exp.add_argument(
        "--slip",
        type=float,
        nargs="+",
        default=[0.0, 0.1, 0.2],
        metavar="P",
        help="slip levels (default: 0 0.1 0.2)",
    )
    exp.add_argument(
        "--rounds",
        type=int,
        default=2,
        metavar="N",
        help="corrective rounds after round 0 (default: 2)",
    )
    exp.add_argument("--seed", type=int, default=0, metavar="S", help="the seed (default: 0)")
    exp.add_argument(
        "--seeds",
        type=int,
        nargs="+",
        metavar="S",
        help="run every slip level once per seed (overrides --seed)",
    )
    exp.add_argument(
        "--episodes",
        type=int,
        default=None,
        metavar="N",
        help="evaluation episodes per round (default: 1000; not with --exact)",
    )
    exp.add_argument(
        "--explainer",
        choices=EXPLAINERS,
        help="explainer (default: $WUMPUS_TUI_EXPLAINER or offline)",
    )
    exp.add_argument(
        "--condition",
        choices=CONDITIONS,
        nargs="+",
        default=["explained"],
        help="study condition (default: explained); several (e.g. explained none) run on the "
        "same seeds and print their paired difference",
    )
    exp.add_argument(
        "--learner",
        choices=("people", "paper"),
        default="people",
        help="reward learner: people (time never pays, weighted games; default) or paper "
        "(the paper's: equal weights, reward free in sign)",
    )
    exp.add_argument(
        "--failure-weight",
        type=float,
        default=0.3,
        metavar="W",
        help="weight of a game that did not reach the goal (learner people; default 0.3)",
    )
    exp.add_argument(
        "--recency-weight",
        type=float,
        default=3.0,
        metavar="W",
        help="weight of a corrective round's own new games (learner people; default 3)",
    )
    exp.add_argument(
        "--json",
        action="store_true",
        help='print one JSON object {"rows": [...], "seconds": total, "version": V}',
    )
    exp.add_argument(
        "--plots",
        type=folder_argument,
        metavar="DIR",
        help="write PNG violin plots of the Shapley values per slip level",
    )
    exp.add_argument(
        "--sampling",
        choices=("uniform", "recency"),
        default="uniform",
        help="how a corrective round draws its 10 earlier demonstrations: uniform (the "
        "paper, default) or recency (later rounds weigh more)",
    )
    exp.add_argument(
        "--workers", type=int, default=2, metavar="N", help="parallel processes (default: 2)"
    )
    exp.add_argument(
        "--exact",
        action="store_true",
        help="evaluate policies exactly by dynamic programming (episodes 0)",
    )
    _add_sessions_dir(exp, top=False, help=EXPERIMENT_SESSIONS_DIR_HELP)

    con = commands.add_parser(
        "consistency",
        help="the explainer consistency test on a saved round",
        description="Ask the explainer RUNS times about the same saved round and measure "
        "how much the recommendations agree.",
    )
    con.add_argument("session", metavar="SESSION", help="session id or file")
    con.add_argument("--runs", type=int, default=10, metavar="N", help="runs (default: 10)")
    con.add_argument(
        "--round",
        type=int,
        metavar="N",
        help="round to explain (default: the last one with Shapley values)",
    )
    con.add_argument(
        "--explainer",
        choices=EXPLAINERS,
        help="explainer (default: $WUMPUS_TUI_EXPLAINER or offline)",
    )
    con.add_argument("--json", action="store_true", help="print the numbers as JSON")
    _add_sessions_dir(con, top=False)

    ses = commands.add_parser(
        "sessions",
        help="list sessions and where each stands",
        description="List every session file of the sessions folder with where it stands; "
        "unreadable files are listed with the reason.",
    )
    ses.add_argument("--json", action="store_true", help="print the listing as JSON")
    _add_sessions_dir(ses, top=False)

    from wumpus_tui.cli_export import add_export_parser  # argparse only, like this file

    _add_sessions_dir(add_export_parser(commands), top=False)
    from wumpus_tui.cli_study import add_study_parser  # argparse only, like this file

    add_study_parser(commands)
    return parser


SESSIONS_HINT = "To see your sessions and their ids, run: wumpus-tui sessions"
"""Said after a `--session` that cannot be opened (issue 13)."""


def run_tui(args: argparse.Namespace) -> int:
    """Start the app; with `--session`, check the file first (never start on a bad one)."""
    explainer = explainer_settings(None)
    if args.sessions_dir is not None or args.session is not None:
        from engine.session import SessionError, SessionStore

        store = SessionStore(args.sessions_dir)  # issue 12: a folder name no system accepts
        if args.session is not None:
            try:
                store.load(store.resolve(args.session))  # raises SessionError naming the file
            except SessionError as error:
                raise SessionError(
                    error.problem,
                    path=error.path,
                    field=error.field,
                    message=f"{error}. {SESSIONS_HINT}",
                ) from error
    try:
        from wumpus_tui.factory import run_app
    except ImportError as error:
        raise RuntimeError(f"the terminal app cannot start ({error})") from error
    result = run_app(args.sessions_dir, args.session, explainer)
    return result if isinstance(result, int) else 0


def main(argv: Sequence[str] | None = None) -> int:
    """Run `wumpus-tui` with `argv` (default: the process's arguments); return the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exit_:  # --help, --version (0) and usage errors (2)
        return int(exit_.code or 0)
    previous = None
    in_main_thread = threading.current_thread() is threading.main_thread()
    if args.command is not None and in_main_thread:  # the TUI has its own signal handling
        previous = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        if args.command == "experiment":
            from wumpus_tui.cli_commands import run_experiment_command

            return run_experiment_command(args)
        if args.command == "consistency":
            from wumpus_tui.cli_commands import run_consistency_command

            return run_consistency_command(args)
        if args.command == "sessions":
            from wumpus_tui.cli_commands import run_sessions_command

            return run_sessions_command(args)
        if args.command == "export":
            from wumpus_tui.cli_export import run_export_command

            return run_export_command(args)
        if args.command == "study":
            from wumpus_tui.cli_study import run_study_command

            return run_study_command(args)
        return run_tui(args)
    except UsageError as error:
        parser.print_usage(sys.stderr)
        print(f"{PROG}: error: {error}", file=sys.stderr)
        return 2
    except Terminated:
        print(f"{PROG}: terminated", file=sys.stderr)
        return 143
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130
    except Exception as error:  # one clear line, never a traceback
        print(f"{PROG}: error: {_describe(error)}", file=sys.stderr)
        return 1
    finally:
        if previous is not None:  # an in-process caller (a test, a notebook) keeps its own
            signal.signal(signal.SIGTERM, previous)


def _describe(error: BaseException) -> str:
    """An error as one line: its message, or its type when it has none."""
    text = " ".join(str(error).split())
    # Issue 12: an error may quote a path or a value from outside; no control reaches stderr.
    text = "".join(ch if ch.isprintable() else ch.encode("unicode_escape").decode() for ch in text)
    return text or type(error).__name__


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
