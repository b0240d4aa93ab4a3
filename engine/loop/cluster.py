"""Where a sweep's jobs run: the local process pool (the default) or Ray (DESIGN §16).

One job interface for both executors: the caller builds `jobs` (argument tuples for one
module-level `job` function) and gets the results back in the order of `jobs`, whichever
executor ran them. So the experiment and the study's simulations build and collect their jobs
once, and choosing `--cluster ray` changes where the work runs, never what it computes: the
same seeds give the same sessions, bit for bit but wall times.

The difference that shows: under the pool each job writes its own session file as it goes
(a worker shares this machine's disk); under Ray a job may run on another machine, so it
returns its session and only the driver writes (`on_result`, called here as each job ends).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, Literal, TypeVar, get_args

from engine.loop.job_errors import ClusterError, JobFailed

__all__ = ["CLUSTERS", "Cluster", "ClusterError", "JobFailed", "check_cluster", "run_jobs"]

Result = TypeVar("Result")
Cluster = Literal["local", "ray"]
"""`local`: a process pool on this machine's cores; `ray`: Ray tasks (a local Ray started for
the run, or a running cluster joined by its address)."""
CLUSTERS: tuple[str, ...] = get_args(Cluster)


def check_cluster(cluster: str) -> Cluster:
    """`cluster` if it names an executor, else a `ValueError` listing the ones there are."""
    if cluster not in CLUSTERS:
        raise ValueError(f"cluster must be one of {', '.join(CLUSTERS)}, got {cluster!r}")
    return cluster  # type: ignore[return-value]


def run_jobs(
    job: Callable[..., Result],
    jobs: Sequence[tuple[Any, ...]],
    workers: int,
    progress: Callable[[Any], None] | None,
    *,
    cluster: Cluster = "local",
    address: str | None = None,
    forward: Callable[[Any], bool] | None = None,
    warm_up: Callable[[], object] | None = None,
    on_result: Callable[[int, Result], None] | None = None,
) -> list[Result]:
    """Run `job(*args, progress=..., should_stop=...)` for every `args` in `jobs`; the results
    in the order of `jobs`.

    `workers` processes (local) or CPUs of a local Ray (`address` None and no `RAY_ADDRESS`);
    `address` joins a running Ray cluster instead. `progress` receives, in this process, the
    events `forward` keeps. `on_result(index, result)` runs here as each job finishes (in the
    order they finish; after all of them under the pool). Ctrl+C or any failure stops every
    job before it propagates, and leaves no worker process behind.
    """
    check_cluster(cluster)
    if cluster == "ray":
        from engine.loop.ray_jobs import run_on_ray

        return run_on_ray(
            job,
            jobs,
            workers,
            progress,
            address=address,
            forward=forward,
            on_result=on_result,
        )
    from engine.loop.parallel import run_in_processes

    results = run_in_processes(job, jobs, workers, progress, forward=forward, warm_up=warm_up)
    if on_result is not None:
        for index, result in enumerate(results):
            on_result(index, result)
    return results
