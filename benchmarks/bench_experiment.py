"""The headless experiment end to end, and one round of the pipeline warm.

Targets (issue 5): `wumpus-tui experiment --slip 0 0.1 0.2 --rounds 2` in <= 15 s with
start-up included (the real console command, timed in a subprocess); one round <= 1 s warm.
Serial (`--workers 1`) and parallel (`--workers 2`) runs are timed in the same run and their
ratio printed, since the two shared cores make absolute times drift. Issue 11: the 10-seed
loop of both conditions (`--seeds 0..9 --exact --condition explained none`, 90 rounds per
condition) in <= 60 s per condition on two cores, against the summed training time of its
rounds (the work a single process would do serially).
"""

from __future__ import annotations

import json
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

from benchmarks.timing import print_table, verdict

COMMAND = ["experiment", "--slip", "0", "0.1", "0.2", "--rounds", "2", "--json"]


def _console_command() -> list[str]:
    """The installed `wumpus-tui` script, or `python -m wumpus_tui` in a bare checkout."""
    script = shutil.which("wumpus-tui")
    return [script] if script else [sys.executable, "-m", "wumpus_tui"]


def time_command(workers: int, extra: tuple[str, ...] = ()) -> tuple[float, float, float]:
    """Wall time of the whole command, the time it reports itself, and its summed train time."""
    start = time.perf_counter()
    done = subprocess.run(
        [*_console_command(), *COMMAND, "--workers", str(workers), *extra],
        capture_output=True,
        text=True,
        check=True,
    )
    wall = time.perf_counter() - start
    data = json.loads(done.stdout)
    return wall, data["seconds"], sum(row["train_seconds"] for row in data["rows"])


def time_round(repeat: int = 5) -> list[float]:
    """Seconds of `run_round` on round 0 (15 naive demonstrations, defaults), warm."""
    from engine.loop.pipeline import run_round
    from engine.session import Session, WorldSettings
    from engine.simulation import simulate_demonstrations

    times = []
    for i in range(repeat + 1):
        session = Session(id=f"bench-{i}", name="bench", world=WorldSettings(slip=0.1))
        demos = simulate_demonstrations(session.world.to_config(), "naive", 15, i)
        session = session.changed(demonstrations=demos)
        start = time.perf_counter()
        run_round(session, save=lambda _s: None)
        if i:  # the first call pays torch's import and first-call costs
            times.append(time.perf_counter() - start)
    return times


def main() -> None:
    """Print the experiment table (serial vs parallel) and the warm-round table."""
    rows = []
    results = {}
    for label, extra in (("1 seed", ()), ("--seeds 0 1 2", ("--seeds", "0", "1", "2"))):
        for workers in (1, 2):
            wall, reported, train = time_command(workers, extra)
            results[(label, workers)] = wall
            target = 15.0 if not extra else None
            ok = verdict(wall <= target) if target else "-"
            rows.append([label, f"workers {workers}", wall, reported, train, target or "-", ok])
    print_table(
        "wumpus-tui experiment --slip 0 0.1 0.2 --rounds 2 (subprocess, start-up included)",
        ["seeds", "run", "wall s", "reported s", "sum train s", "target s", "verdict"],
        rows,
    )
    for label in ("1 seed", "--seeds 0 1 2"):
        ratio = results[(label, 1)] / results[(label, 2)]
        print(f"serial / parallel wall-time ratio, {label}: {ratio:.2f}x")

    start = time.perf_counter()
    loop = [*COMMAND[:5], "--seeds", *map(str, range(10)), "--exact"]
    loop += ["--condition", "explained", "none", "--json", "--workers", "2"]
    done = subprocess.run([*_console_command(), *loop], capture_output=True, text=True, check=True)
    wall = time.perf_counter() - start
    data = json.loads(done.stdout)
    train = sum(row["train_seconds"] for row in data["rows"])
    per_condition = wall / 2
    print_table(
        "10-seed loop, explained and none (180 rounds, exact evaluation, 2 workers)",
        ["wall s", "per condition s", "sum train s", "wall / train", "target s", "verdict"],
        [[wall, per_condition, train, wall / train, 60.0, verdict(per_condition <= 60.0)]],
    )
    times = time_round()
    median = statistics.median(times)
    print_table(
        "One round warm (round 0, 15 naive demonstrations, slip 0.1, 1000 episodes)",
        ["median s", "min s", "max s", "target s", "verdict"],
        [[median, min(times), max(times), 1.0, verdict(median <= 1.0)]],
    )


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    main()
