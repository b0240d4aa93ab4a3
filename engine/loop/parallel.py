"""Jobs in parallel processes (both cores of this machine): `run_experiment`'s sessions.

Generic: the caller passes the job function (`simulate_session`) and its arguments, so this
module knows nothing of experiments and the experiment imports it, never the reverse.
Workers are forked once the heavy imports are warm (`warm_up`), so torch is imported and its
first-call costs are paid once, not once per process. An interrupt is the parent's alone:
workers ignore Ctrl+C, the parent sets a stop event that every running job checks (a round:
between learning iterations), cancels the jobs not started, and reads the progress queue until the
workers are idle (a worker blocked on a full queue would never see the stop). What a stopped
job saved before stays saved.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import queue
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import replace
from typing import TYPE_CHECKING, Any, TypeVar

from engine.errors import Cancelled

if TYPE_CHECKING:
    from concurrent.futures import Future
    from multiprocessing.context import BaseContext
    from multiprocessing.queues import Queue
    from multiprocessing.synchronize import Event

    from engine.irl import IRLSettings

Result = TypeVar("Result")
ProgressCallback = Callable[[Any], None]
"""Receives the progress events a job reports (in the parent process)."""
EventFilter = Callable[[Any], bool]
"""Whether a worker sends an event to the parent (the rest are dropped: the queue is a pipe)."""

_worker_events: Queue[Any] | None = None
"""In a worker process only: the queue its progress events go to (set by `_init_worker`)."""
_worker_stop: Event | None = None
"""In a worker process only: the event the parent sets to stop every job."""
_worker_forward: EventFilter | None = None
"""In a worker process only: which progress events are sent to the parent (None: all)."""

STOP_GRACE_SECONDS = 10.0
"""How long an interrupted run waits for its workers to stop before it kills them."""


def _init_worker(events: Queue[Any], stop: Event, forward: EventFilter | None) -> None:
    """Worker start-up: one torch/BLAS thread per process (two processes share two cores).

    Ctrl+C reaches every process of the terminal's group; workers ignore it and stop when
    the parent sets `stop` instead, so the parent alone decides, and no worker goes on to
    its next job (or blocks on a queue nobody reads) after an interrupt.
    """
    global _worker_events, _worker_stop, _worker_forward
    # A group-wide SIGTERM (a supervisor stopping the job) is the parent's to handle too: it
    # stops the workers through `stop`, and kills them after the grace period.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    _die_with_parent()
    _worker_events, _worker_stop, _worker_forward = events, stop, forward
    os.environ["OMP_NUM_THREADS"] = "1"
    if "torch" in sys.modules:
        sys.modules["torch"].set_num_threads(1)
    # BLAS threads spin-wait after each call: two processes with two each starve each other.
    with contextlib.suppress(ImportError):
        from threadpoolctl import threadpool_limits

        threadpool_limits(limits=1)


def _worker_progress(event: Any) -> None:
    """Send a progress event to the parent, if the caller's filter keeps it."""
    if _worker_events is not None and (_worker_forward is None or _worker_forward(event)):
        _worker_events.put(event)


def _run_job(job: Callable[..., Result], args: tuple[Any, ...]) -> Result:
    """A worker's job: `job(*args, progress=..., should_stop=...)`, its result pickled back."""
    stop = _worker_stop.is_set if _worker_stop is not None else None
    try:
        return job(*args, progress=_worker_progress, should_stop=stop)
    except Cancelled as error:  # the parent needs the fact, not what the job held
        raise Cancelled(str(error)) from None


def warm_up(slip: float, irl_settings: IRLSettings | None = None) -> None:
    """Import torch and pay its first-call costs once, before forking workers that learn.

    Why: a forked child inherits the warm interpreter; otherwise each worker spends seconds
    importing torch and running its first slow iterations. A job that learns rewards passes
    this (with its slip and learner settings) as `run_in_processes(..., warm_up=...)`.
    """
    import torch

    from engine.irl import IRLSettings, learn_reward
    from engine.simulation import simulate_demonstrations
    from engine.world import WorldConfig

    torch.set_num_threads(1)
    config = WorldConfig(slip=slip)
    demos = simulate_demonstrations(config, "naive", 2, 0)
    base = irl_settings or IRLSettings()
    tiny = replace(base, max_iterations=3, min_iterations=0)
    learn_reward(config, demos, seed=0, settings=tiny)


def _die_with_parent() -> None:
    """On Linux, have the kernel kill this worker if the parent dies (even by SIGKILL), so
    a worker that ignores SIGINT and SIGTERM can never be orphaned. Elsewhere a no-op."""
    if not sys.platform.startswith("linux"):
        return
    with contextlib.suppress(Exception):
        import ctypes

        pr_set_pdeathsig = 1
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(pr_set_pdeathsig, signal.SIGKILL)


@contextlib.contextmanager
def _interrupts_held() -> Iterator[None]:
    """Ignore SIGINT and SIGTERM while workers start: a child started now inherits "ignored"
    (through exec too, under spawn) instead of dying mid-start with a traceback. An interrupt
    in this short window is lost; the next one works."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    held = {sig: signal.signal(sig, signal.SIG_IGN) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, handler in held.items():
            signal.signal(sig, handler)


def _context() -> BaseContext:
    """The multiprocessing context: fork where the platform allows (cheap start, warm imports)."""
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("fork" if "fork" in methods else None)


@contextlib.contextmanager
def _pool(
    workers: int,
    context: BaseContext,
    events: Queue[Any],
    stop: Event,
    forward: EventFilter | None,
) -> Iterator[ProcessPoolExecutor]:
    """A process pool whose workers report to `events` and stop when `stop` is set."""
    pool = ProcessPoolExecutor(
        max_workers=workers,
        mp_context=context,
        initializer=_init_worker,
        initargs=(events, stop, forward),
    )
    try:
        yield pool
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _collect(
    futures: dict[Future[Any], int],
    results: dict[int, Any],
    events: Queue[Any],
    progress: ProgressCallback | None,
) -> None:
    """Wait for every job, passing progress on; a failed job's error is raised here."""
    pending = set(futures)
    while pending:
        done, pending = wait(pending, timeout=0.1, return_when=FIRST_COMPLETED)
        _drain(events, progress)
        for future in done:
            results[futures[future]] = future.result()
    _drain(events, progress)


def _stop_workers(
    pool: ProcessPoolExecutor, futures: dict[Future[Any], int], events: Queue[Any], stop: Event
) -> None:
    """Cancel the jobs not started, ask the running ones to stop, and wait for them while
    reading their queue; kill any still running after `STOP_GRACE_SECONDS`.

    A second Ctrl+C while this runs is swallowed: leaving now would orphan the workers.
    """
    stop.set()
    for future in futures:
        future.cancel()
    deadline = time.monotonic() + STOP_GRACE_SECONDS
    running = [future for future in futures if not future.done()]
    while running and time.monotonic() < deadline:
        with contextlib.suppress(BaseException):
            wait(running, timeout=0.1)
            _drain(events, None)
        running = [future for future in running if not future.done()]
    if running:
        # No public way to end a pool's workers before Python 3.14 (terminate_workers).
        for process in list(getattr(pool, "_processes", {}).values()):
            with contextlib.suppress(Exception):
                process.kill()


def _drain(events: Queue[Any], progress: ProgressCallback | None) -> None:
    """Pass the workers' queued progress events on to `progress`."""
    while True:
        try:
            if events.empty():
                return
            event = events.get()
        except (queue.Empty, OSError, EOFError):
            return
        if progress is not None:
            progress(event)


def run_in_processes(
    job: Callable[..., Result],
    jobs: Sequence[tuple[Any, ...]],
    workers: int,
    progress: ProgressCallback | None,
    *,
    forward: EventFilter | None = None,
    warm_up: Callable[[], object] | None = None,
) -> list[Result]:
    """Run `job(*args, progress=..., should_stop=...)` for every `args` in `jobs` in `workers`
    processes; the results in the order of `jobs`.

    `job` must be a module-level function (workers receive it pickled by name), and stop at
    its next check once `should_stop()` is true. Its progress events reach `progress` in this
    process, those `forward` keeps (None: all). `warm_up` runs here once before the workers
    fork (only under fork: only forked children inherit a warm interpreter). On any exception
    here (Ctrl+C, SIGTERM turned into one by the CLI, a failed job) the workers are stopped
    before it propagates, and none is left behind.
    """
    context = _context()
    if warm_up is not None and context.get_start_method() == "fork":
        warm_up()
    events, stop = context.SimpleQueue(), context.Event()
    results: dict[int, Result] = {}
    futures: dict[Any, int] = {}
    with _pool(workers, context, events, stop, forward) as pool:
        try:
            with _interrupts_held():  # the first submit starts the workers
                for number, args in enumerate(jobs):
                    futures[pool.submit(_run_job, job, tuple(args))] = number
            _collect(futures, results, events, progress)
        except BaseException:
            _stop_workers(pool, futures, events, stop)
            raise
    return [results[number] for number in range(len(jobs))]
