"""Rounds per second on the process pool and on Ray, Ray's start-up, the driver's writes.

Run `python -m benchmarks.run cluster`. Same jobs, same machine, one run (the two shared cores
make absolute times drift, so the ratios are the figures): the experiment's sessions (slips 0
and 0.1, seeds 0-3, 1 corrective round, exact evaluation: 16 rounds) on the pool of 2 workers
and as Ray tasks on a local Ray of 2 CPUs, already started (throughput), then Ray's start-up
and shut-down alone. Target (issue 23): Ray within 1.3x of the pool's throughput once started.

Then, on paper: the 7,200-round power run (100 simulated studies x 24 participants x 3
rounds) from the measured per-round cost, here and on N nodes of 2 cores, and where the
driver becomes the bottleneck: on Ray the driver writes every session, so it can absorb at
most (session writes per second, measured here) x (rounds per session) rounds per second.
"""

from __future__ import annotations

import os
import time
from dataclasses import replace
from pathlib import Path
from tempfile import TemporaryDirectory

from benchmarks.timing import print_table, verdict

SLIPS = (0.0, 0.1)
SEEDS = (0, 1, 2, 3)
ROUNDS = 1
POWER_ROUNDS = 7200
ROUNDS_PER_PARTICIPANT = 3
TARGET_RATIO = 1.3


def _settings(folder: Path, cluster: str):
    from engine.loop.experiment import ExperimentSettings

    return ExperimentSettings(
        slips=SLIPS,
        seeds=SEEDS,
        rounds=ROUNDS,
        exact_evaluation=True,
        workers=2,
        sessions_dir=folder,
        cluster=cluster,  # type: ignore[arg-type]
    )


def _timed_run(folder: Path, cluster: str) -> float:
    from engine.loop.experiment import run_experiment

    start = time.perf_counter()
    run_experiment(_settings(folder, cluster))
    return time.perf_counter() - start


def _ray_start_stop() -> tuple[float, float]:
    """Seconds to start a local Ray of 2 CPUs and run one trivial task; seconds to shut it down."""
    import ray

    start = time.perf_counter()
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, logging_level="ERROR")
    ray.get(ray.remote(lambda: 1).remote())
    started = time.perf_counter() - start
    start = time.perf_counter()
    ray.shutdown()
    return started, time.perf_counter() - start


def _writes_per_second(folder: Path, count: int = 20) -> float:
    """The driver's session writes per second: a finished 2-round session, saved `count` times."""
    from engine.loop.experiment import run_experiment
    from engine.session import SessionStore
    from engine.session.locked_save import LockedSaver

    session = run_experiment(
        replace(_settings(folder / "one", "local"), slips=(0.1,), seeds=(0,), workers=1)
    ).sessions[0]
    saver = LockedSaver(SessionStore(folder / "writes"))
    start = time.perf_counter()
    for i in range(count):
        saver(session.changed(id=f"w-{i}"))
        saver.close()
    return count / (time.perf_counter() - start)


def main() -> None:
    """Print the table and the power run's figures on paper."""
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    import ray

    rounds = len(SLIPS) * len(SEEDS) * (ROUNDS + 1)
    with TemporaryDirectory() as tmp:
        folder = Path(tmp)
        _timed_run(folder / "warm", "local")  # imports and first calls paid
        pool = _timed_run(folder / "pool", "local")
        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, logging_level="ERROR")
        try:
            _timed_run(folder / "ray-warm", "ray")  # workers started, imports paid
            on_ray = _timed_run(folder / "ray", "ray")
        finally:
            ray.shutdown()
        started, stopped = _ray_start_stop()
        writes = _writes_per_second(folder)
    ratio = on_ray / pool
    print_table(
        f"{rounds} rounds (slips 0 0.1, seeds 0-3, --rounds {ROUNDS}, exact), 2 workers",
        ["executor", "seconds", "rounds/s", "vs pool"],
        [
            ["process pool", pool, rounds / pool, 1.0],
            ["Ray tasks (started)", on_ray, rounds / on_ray, ratio],
        ],
    )
    print(f"Ray within {TARGET_RATIO}x of the pool: {ratio:.2f}x {verdict(ratio <= TARGET_RATIO)}")
    print(f"Ray start-up (local, 2 CPUs, one task): {started:.1f} s; shut-down {stopped:.1f} s")
    per_round_core = pool * 2 / rounds  # core-seconds per round on the pool
    here = POWER_ROUNDS * per_round_core / 2
    driver_limit = writes * ROUNDS_PER_PARTICIPANT
    print_table(
        f"On paper: the {POWER_ROUNDS}-round power run ({per_round_core:.2f} core-s per round)",
        ["where", "minutes", "rounds/s needed of the driver"],
        [
            ["this machine, pool (2 cores)", here / 60, 2 / per_round_core],
            *[
                [f"Ray, {n} nodes x 2 cores", (here / n + started) / 60, 2 * n / per_round_core]
                for n in (4, 16, 64)
            ],
        ],
    )
    print(
        f"driver: {writes:.0f} session writes/s, so at most {driver_limit:.0f} rounds/s "
        f"({ROUNDS_PER_PARTICIPANT} rounds a session): the bottleneck past "
        f"{driver_limit * per_round_core / 2:.0f} nodes of 2 cores"
    )


if __name__ == "__main__":
    main()
