"""Quitting while a round's stage will not stop: how long `q` waits before it shuts the
round's thread out and leaves.

Target: no more than `STOP_TIMEOUT` (1 s) plus 0.5 s; the test suite only checks, by events,
that quitting does not wait for the stage (issue 13: time belongs here, not in tests).
"""

from __future__ import annotations

import asyncio
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

from benchmarks.timing import print_table, verdict


async def quit_wait(folder: Path) -> float:
    """Seconds from `q` to the app's exit while the round's stage ignores `should_stop`."""
    from engine.session import SessionStore
    from engine.simulation import simulate_demonstrations
    from engine.stages import RoundProgress, Stage
    from wumpus_tui.factory import make_app

    store = SessionStore(folder)
    session = store.new_session("bench")
    demos = simulate_demonstrations(session.world.to_config(), "optimal", 15, 0)
    session = session.changed(demonstrations=demos)
    store.save(session)
    started, release = threading.Event(), threading.Event()

    def stuck_round(session: Any, *, progress: Any, **_: Any) -> Any:
        progress(RoundProgress(Stage.TRAIN, 0.5, "Learning", 1.0))
        started.set()
        release.wait(30)  # a stage that never looks at should_stop
        raise RuntimeError("released after the benchmark")

    app = make_app(folder, examples_dir=None, round_runner=stuck_round, warm_up=False)
    async with app.run_test(size=(80, 24)) as pilot:
        app.open_session(session.id)
        while not started.is_set():
            await asyncio.sleep(0.01)
        begin = time.perf_counter()
        await pilot.press("q")
        while app.is_running and app._exit_renderables is None:
            await asyncio.sleep(0.01)
        seconds = time.perf_counter() - begin
    release.set()
    return seconds


def main() -> None:
    """Measure the wait and print it against its target."""
    from wumpus_tui.round_worker import STOP_TIMEOUT

    with tempfile.TemporaryDirectory() as tmp:
        seconds = asyncio.run(quit_wait(Path(tmp)))
    target = STOP_TIMEOUT + 0.5
    rows = [
        (
            "q with a stuck round -> exit (s)",
            seconds,
            target,
            seconds / target,
            verdict(seconds <= target),
        )
    ]
    print_table("Quitting", ("measure", "value", "target", "ratio", "verdict"), rows)


if __name__ == "__main__":
    main()
