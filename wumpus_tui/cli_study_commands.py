"""The work of `wumpus-tui study new|add|status|simulate|report` (DESIGN §15).

Apart from `cli_study.py` so that parsing never imports the engine. Results go to stdout,
progress to stderr; a study error is one clear line (the CLI's `main` prints it). Every
text from a study's files is printed through `printable` (no escape reaches the terminal).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from typing import Any

from wumpus_tui.cli_support import UsageError

NEXT_STEPS = """\
Next:
  1. Edit {consent} (what participants agree to).
  2. Add participants and write their codes down (they are shown once):
       wumpus-tui study add {folder} --participants 24
  3. Each participant joins with their code:
       wumpus-tui study join {folder}
  4. Follow them, then write the report:
       wumpus-tui study status {folder}
       wumpus-tui study report {folder} --out {folder}-report
  To try the report first: wumpus-tui study simulate {folder} --participants 12"""


FLAGS = {
    "map_name": "--map",
    "monster_start": "--map",
    "slip": "--slip",
    "title": "--title",
    "conditions": "--conditions",
    "explainer": "--explainer",
    "max_rounds": "--max-rounds",
    "seed": "--seed",
}
"""The `study new` flag of each settings field, so a refusal names what the user typed."""


def _printable(text: object) -> str:
    from engine.session.errors import printable

    return printable(str(text))


def run_new(args: argparse.Namespace) -> int:
    """Make the study folder; print what to do next."""
    from pydantic import ValidationError

    from engine.session import WorldSettings
    from engine.study import Study, StudySettings
    from engine.study.settings import validation_problem

    try:
        world = WorldSettings(map_name=args.map, slip=args.slip)
        settings = StudySettings(
            title=args.title,
            conditions=tuple(args.conditions),
            world=world,
            explainer=args.explainer,
            max_rounds=args.max_rounds,
            seed=args.seed,
        )
    except ValidationError as error:
        text = validation_problem(error)
        field, _, rest = text.partition(": ")
        if field.split(".")[-1] in FLAGS:
            raise UsageError(f"{FLAGS[field.split('.')[-1]]}: {rest}") from None
        raise UsageError(f"--map: {text}") from None  # the world refusing the map as a whole
    study = Study.create(args.folder, settings)
    print(f"Made the study {_printable(settings.title)!r} in {_printable(study.folder)}")
    print(
        f"Conditions: {', '.join(settings.conditions)}; map {world.map_name}, slip "
        f"{world.slip:g}; {settings.max_rounds} corrective rounds; explainer {settings.explainer}."
    )
    folder = _printable(study.folder)
    print(NEXT_STEPS.format(folder=folder, consent=_printable(study.folder / "consent.md")))
    return 0


def _open(args: argparse.Namespace) -> Any:
    from engine.study import Study

    return Study.open(args.folder)


def run_add(args: argparse.Namespace) -> int:
    """Add participants; print each one's id, condition and code, once."""
    study = _open(args)
    if args.condition is not None and args.condition not in study.settings.conditions:
        words = ", ".join(study.settings.conditions)
        raise UsageError(f"--condition: {args.condition} is not one of this study's ({words})")
    added = study.add_participants(args.participants, args.condition)
    if args.json:
        rows = [
            {"id": new.participant.id, "condition": new.participant.condition, "code": new.code}
            for new in added
        ]
        print(json.dumps({"participants": rows}, indent=1))
        return 0
    print(f"{'id':<6} {'condition':<10} code")
    for new in added:
        print(f"{new.participant.id:<6} {new.participant.condition:<10} {new.code}")
    print(
        f"Added {len(added)} participant{'s' if len(added) != 1 else ''}. Write the codes down "
        "now: they are not stored and cannot be shown again.",
        file=sys.stderr,
    )
    return 0


def run_status(args: argparse.Namespace) -> int:
    """Print where every participant stands (a table, or JSON)."""
    study = _open(args)
    rows = study.status()
    if args.json:
        print(json.dumps({"participants": [row.to_json() for row in rows]}, indent=1))
        return 0
    print(f"{_printable(study.settings.title)}: {len(rows)} participants")
    header = f"{'id':<6} {'condition':<10} {'stage':<12} {'games':>5} {'last win':>8} "
    print(header + f"{'rated':<5} {'interview':<9} last seen")
    for row in rows:
        win = f"{row.last_win_rate:.2f}" if row.last_win_rate is not None else "-"
        print(
            f"{row.id:<6} {row.condition:<10} {row.stage:<12} {row.games:>5} {win:>8} "
            f"{'yes' if row.rated else 'no':<5} {'done' if row.interview_done else '-':<9} "
            f"{row.last_seen or '-'}"
        )
        if row.error:
            print(f"       {_printable(row.error)}")
    return 0


def run_simulate(args: argparse.Namespace) -> int:
    """Run simulated participants through the study; print what each did."""
    from engine.study.simulate import SimulationProgress, simulate_study

    study = _open(args)
    total = args.participants
    started = time.perf_counter()
    finished = 0

    def on_progress(event: SimulationProgress) -> None:
        nonlocal finished
        if event.finished:
            finished += 1
            print(
                f"[{time.perf_counter() - started:6.1f}s] {event.participant} done "
                f"({finished} of {total})",
                file=sys.stderr,
                flush=True,
            )

    result = simulate_study(
        study.folder,
        total,
        people=args.people,
        seed=args.seed,
        workers=args.workers,
        progress=on_progress,
    )
    for run in result.participants:
        rates = " ".join(f"{w:.2f}" for w in run.win_rates)
        state = "done" if run.done else "not finished"
        print(
            f"{run.id} {run.condition:<10} {run.temperament:<9} {run.games:>3} games, "
            f"win rate by round {rates or '-'} ({state})"
        )
    print(
        f"Simulated {len(result.participants)} participants in {result.seconds:.1f} s. "
        f"Next: wumpus-tui study report {_printable(study.folder)} --out REPORT"
    )
    return 0


def run_report(args: argparse.Namespace) -> int:
    """Write the report; print where, and the headline comparison."""
    from engine.study.report import difference_sentence, write_report

    study = _open(args)
    files = write_report(study, args.out)
    print(f"Wrote {_printable(files.report)}")
    print(f"  numbers: {_printable(files.numbers)}")
    print(f"  figures: {', '.join(_printable(p.name) for p in files.figures)}")
    print(f"  tables:  {_printable(args.out / 'tables')}")
    print(difference_sentence(files.data))
    return 0
