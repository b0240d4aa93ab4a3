"""`wumpus-tui study power DIR ...` (DESIGN §15, §16): how many participants a study needs.

The parser imports no engine (`--help` answers at once); the command runs
`engine.study.power.study_power` on the pool or on Ray and prints a table (or `--json`), and
with `--plot FILE` a PNG of power against participants.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from wumpus_tui.cli_support import (
    UsageError,
    add_cluster_arguments,
    check_cluster_arguments,
    whole_number,
)

PEOPLE = ("hesitant", "clumsy", "careless", "mixed")


_positive = whole_number(1)
_natural = whole_number(0)


def add_power_parser(actions: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """`study power` among the study's actions."""
    power = actions.add_parser(
        "power",
        help="how many participants the study needs: simulated studies, counted",
        description="Run STUDIES simulated studies of the study in DIR (its world, loop and "
        "conditions; simulated people; nothing is written) and, for each number of "
        "participants, print the share of studies whose report finds the difference between "
        "conditions (explained vs none, else every pair): the 95%% interval of the "
        "difference above 0, at round 1 and at the last round, with its own 95%% Wilson "
        "interval and the mean difference. The same seed gives the same table.",
    )
    power.add_argument("folder", type=Path, metavar="DIR")
    power.add_argument(
        "--participants",
        type=_positive,
        nargs="+",
        required=True,
        metavar="N",
        help="study sizes to try, e.g. 6 12 24",
    )
    power.add_argument(
        "--studies", type=_positive, default=100, metavar="K", help="simulated studies (100)"
    )
    power.add_argument("--people", choices=PEOPLE, default="mixed", help="(default: mixed)")
    power.add_argument("--seed", type=_natural, default=0, metavar="S", help="(default: 0)")
    power.add_argument(
        "--workers", type=_positive, default=2, metavar="N", help="parallel processes (2)"
    )
    power.add_argument("--json", action="store_true", help='print {"rows": [...], ...}')
    power.add_argument("--plot", type=Path, metavar="FILE", help="also write a PNG")
    add_cluster_arguments(power)
    return power


def format_power_table(rows: list[Any], title: str) -> str:
    """The power table as text, one line per size, comparison and round."""
    lines = [title, "participants  comparison             round  power  95% interval   mean diff"]
    for r in rows:
        lines.append(
            f"{r.participants:>12}  {r.first + ' − ' + r.second:<21}  {r.round:>5}  "
            f"{r.power:>5.2f}  [{r.low:.2f}, {r.high:.2f}]   {r.mean_difference:+.3f}"
            f"   ({r.found} of {r.studies})"
        )
    return "\n".join(lines)


def run_power(args: argparse.Namespace) -> int:
    """Run the simulated studies and print their power."""
    from engine.study.power import study_power
    from engine.study.study import Study

    check_cluster_arguments(args)
    settings = Study.open(args.folder).settings
    total = max(args.participants) * args.studies

    def progress(event: Any) -> None:
        print(f"\r{event.done}/{total} simulated participants", end="", file=sys.stderr)

    try:
        result = study_power(
            settings,
            args.participants,
            args.studies,
            people=args.people,
            seed=args.seed,
            workers=args.workers,
            cluster=args.cluster,
            address=args.ray_address,
            progress=progress,
        )
    except ValueError as error:
        raise UsageError(str(error)) from None
    finally:
        print(file=sys.stderr)
    if args.json:
        out = {
            "rows": [row.to_json() for row in result.rows],
            "studies": result.studies,
            "people": result.people,
            "seed": result.seed,
            "seconds": result.seconds,
        }
        print(json.dumps(out, allow_nan=False, default=lambda v: None))
    else:
        title = (
            f"Power: {result.studies} simulated studies, {result.people} people, seed "
            f"{result.seed}, {result.seconds:.1f} s"
        )
        print(format_power_table(list(result.rows), title))
    if args.plot is not None:
        from engine.study.power_plot import write_power_plot

        print(f"wrote {write_power_plot(result, args.plot)}", file=sys.stderr)
    return 0
