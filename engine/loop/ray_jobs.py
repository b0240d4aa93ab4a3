"""The Ray executor of `engine.loop.cluster`: every job a Ray task (DESIGN §16).

Why Ray and not a scheduler of our own: a sweep of simulated studies outgrows one machine, and
Ray already places tasks on a cluster's nodes, retries a task whose worker died, and cancels.
What this module adds is only what the pool already promises:

- the results in the order of the jobs, whatever order they finish in;
- progress events in the driver: a task puts the events its `forward` keeps on a Ray queue,
  which the driver reads while it waits;
- a worker that dies (killed, out of memory, its node lost) is retried once by Ray
  (`max_retries=1`); a second death raises `JobFailed` with the job's index. A job's own
  exception (a bad setting, `Cancelled`) is raised as itself, never retried;
- Ctrl+C (or any failure) cancels every task still running, by force, and a Ray started for
  the run is shut down before the interrupt propagates: no Ray process outlives the run.

A local Ray (no `address`, no `RAY_ADDRESS`) gets `num_cpus=workers` and a small object store;
usage statistics are off (study data and its metadata never leave the machine unasked).
`ray` is imported here only, inside the functions: it is an optional extra.
"""

from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any, TypeVar

from engine.loop.job_errors import RAY_INSTALL, ClusterError, JobFailed

if TYPE_CHECKING:
    from ray.util.queue import Queue

Result = TypeVar("Result")

OBJECT_STORE_BYTES = 256 * 1024 * 1024
"""The object store of a local Ray: results are session files of a few MB at most."""
POLL_SECONDS = 0.1
"""How often the driver looks at finished tasks and queued progress while it waits."""


def _ray() -> Any:
    """The `ray` module, or a `ClusterError` that says how to install it."""
    try:
        import ray
    except ImportError:
        raise ClusterError(
            f"--cluster ray needs Ray, which is not installed: {RAY_INSTALL}"
        ) from None
    return ray


def _start(ray: Any, workers: int, address: str | None) -> bool:
    """Start a local Ray or join `address` (or `RAY_ADDRESS`); True if this call started one
    (and so must shut it down)."""
    if ray.is_initialized():
        return False
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    joined = address or os.environ.get("RAY_ADDRESS") or None
    options: dict[str, Any] = {
        "include_dashboard": False,
        "log_to_driver": False,
        "logging_level": "ERROR",
        "configure_logging": True,
    }
    try:
        if joined is None:
            ray.init(num_cpus=workers, object_store_memory=OBJECT_STORE_BYTES, **options)
        else:
            ray.init(address=joined, **options)
    except Exception as error:  # Ray's own errors vary by version: one clear line
        where = f"the Ray cluster at {joined}" if joined else "a local Ray"
        raise ClusterError(f"could not start {where}: {error}") from None
    return True


def _task(
    job: Callable[..., Result],
    args: tuple[Any, ...],
    events: Queue | None,
    forward: Callable[[Any], bool] | None,
) -> Result:
    """One job in a Ray worker: one torch/BLAS thread, its kept events to the driver's queue."""
    os.environ["OMP_NUM_THREADS"] = "1"
    with contextlib.suppress(ImportError):
        import torch

        torch.set_num_threads(1)
    with contextlib.suppress(ImportError):
        from threadpoolctl import threadpool_limits

        threadpool_limits(limits=1)

    def progress(event: Any) -> None:
        if events is not None and (forward is None or forward(event)):
            events.put_nowait(event)

    return job(*args, progress=progress, should_stop=None)


def _drain(events: Queue | None, progress: Callable[[Any], None] | None) -> None:
    """Pass the queued progress events on to `progress`."""
    if events is None or progress is None:
        return
    while not events.empty():
        progress(events.get_nowait())


def run_on_ray(
    job: Callable[..., Result],
    jobs: Sequence[tuple[Any, ...]],
    workers: int,
    progress: Callable[[Any], None] | None,
    *,
    address: str | None = None,
    forward: Callable[[Any], bool] | None = None,
    on_result: Callable[[int, Result], None] | None = None,
) -> list[Result]:
    """`engine.loop.cluster.run_jobs` on Ray: every job a task; see the module's docstring."""
    ray = _ray()
    from ray.exceptions import NodeDiedError, WorkerCrashedError

    started = _start(ray, workers, address)
    pending: list[Any] = []
    try:
        from ray.util.queue import Queue

        events = Queue() if progress is not None else None
        remote = ray.remote(num_cpus=1, max_retries=1)(_task)
        index_of = {
            remote.remote(job, tuple(args), events, forward): i for i, args in enumerate(jobs)
        }
        pending = list(index_of)
        results: dict[int, Result] = {}
        while pending:
            done, pending = ray.wait(pending, num_returns=1, timeout=POLL_SECONDS)
            _drain(events, progress)
            for ref in done:
                index = index_of[ref]
                try:
                    results[index] = ray.get(ref)
                except (WorkerCrashedError, NodeDiedError) as error:
                    raise JobFailed(
                        index, f"its worker died twice ({type(error).__name__})"
                    ) from None
                if on_result is not None:
                    on_result(index, results[index])
        _drain(events, progress)
        return [results[i] for i in range(len(jobs))]
    except BaseException:
        for ref in pending:
            with contextlib.suppress(Exception):
                ray.cancel(ref, force=True)
        raise
    finally:
        if started:
            _shutdown(ray)


def _shutdown(ray: Any) -> None:
    """Shut down the Ray this run started; a second Ctrl+C meanwhile is swallowed (leaving
    now would orphan Ray's processes)."""
    deadline = time.monotonic() + 30.0
    while time.monotonic() < deadline:
        try:
            ray.shutdown()
            return
        except KeyboardInterrupt:
            continue
