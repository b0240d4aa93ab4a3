"""TUI responsiveness: first frame after launch, event-loop stalls while a round trains, and
the time from a key press in a demonstration to the grid's redraw.

Targets (DESIGN §12, issue 6): first frame ≤ 0.5 s, longest stall ≤ 50 ms, key → redraw
≤ 16 ms. The first frame is compared with a bare interpreter start in the same run.
"""

from __future__ import annotations

import asyncio
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from benchmarks.timing import print_table, verdict

REPO = Path(__file__).resolve().parents[1]
FIRST_FRAME_TARGET = 0.5
STALL_TARGET = 0.050
KEY_TARGET = 0.016

FIRST_FRAME = """
import sys, time
from wumpus_tui.factory import make_app, EXAMPLES_DIR

def ready(app):
    print("READY", time.time(), flush=True)
    app.exit()

make_app(sys.argv[1], examples_dir=EXAMPLES_DIR, on_ready=ready).run(headless=True)
"""


def _launch(code: str, *args: str) -> float:
    """Seconds from starting a Python process to its READY line (or its end)."""
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    start = time.time()
    out = subprocess.run(
        [sys.executable, "-c", code, *args], capture_output=True, text=True, env=env, check=True
    ).stdout
    for line in out.splitlines():
        if line.startswith("READY"):
            return float(line.split()[1]) - start
    return time.time() - start


def first_frame(folder: Path, runs: int = 5) -> tuple[float, float]:
    """Median seconds to the first frame, and to a bare `python -c pass`."""
    app = statistics.median(_launch(FIRST_FRAME, str(folder)) for _ in range(runs))
    bare = statistics.median(_launch("pass") for _ in range(runs))
    return app, bare


def _session(folder: Path, demonstrations: int, map_name: str = "4x4") -> str:
    """A saved session with `demonstrations` optimal games at slip 0.1 (ready to train)."""
    from engine.session import SessionStore, WorldSettings
    from engine.simulation import simulate_demonstrations

    store = SessionStore(folder)
    session = store.new_session("bench", world=WorldSettings(map_name=map_name, slip=0.1))
    demos = simulate_demonstrations(session.world.to_config(), "optimal", demonstrations, 0)
    session = session.changed(demonstrations=demos)
    store.save(session)
    return session.id


async def training_stall(
    folder: Path, *, warm: bool, map_name: str = "4x4"
) -> tuple[float, float, float]:
    """Longest lateness of a 10 ms timer while a real round trains; mean lateness; seconds.

    `warm`: the app starts on the home screen and its warm-up (torch's one-off import) ends
    before the session opens, as when a person plays 15 games first; otherwise the round
    starts at launch and pays the import while it trains.
    """
    from wumpus_tui.factory import make_app

    session_id = _session(folder, 15, map_name)
    app = make_app(folder, examples_dir=None, replay_autoplay=False)
    lateness: list[float] = []
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        if warm and app.warm_up_thread is not None:
            await asyncio.to_thread(app.warm_up_thread.join)
        expected = [time.perf_counter() + 0.01]

        def tick() -> None:
            now = time.perf_counter()
            if app.round_running:
                lateness.append(max(0.0, now - expected[0]))
            expected[0] = now + 0.01

        app.set_interval(0.01, tick)
        start = time.perf_counter()
        app.open_session(session_id)  # 15 games given: the round trains at once
        while app.round_running or time.perf_counter() - start < 0.2:
            await asyncio.sleep(0.02)
        seconds = time.perf_counter() - start
        # Leave once the results are up: an app shut down while they mount fails to mount.
        while type(app.screen).__name__ != "ResultsScreen" and time.perf_counter() - start < 60:
            await asyncio.sleep(0.02)
        await pilot.pause()
        app.close_session()  # its lock is released for the next measurement of this folder
    return max(lateness, default=0.0), statistics.fmean(lateness or [0.0]), seconds


async def save_stall(folder: Path, repeats: int = 3) -> tuple[float, float, int]:
    """Longest lateness of a 10 ms timer while the App saves the session in `folder` through
    its writer (in a thread, as every game, rating and stage is saved), and while the same
    save runs on the event loop (what a game's save did before issue 15); the file's bytes."""
    from engine.session import SessionStore
    from wumpus_tui.factory import make_app

    (entry,) = SessionStore(folder).list()
    app = make_app(folder, examples_dir=None, replay_autoplay=False, warm_up=False)
    late = {"thread": 0.0, "loop": 0.0}
    async with app.run_test(size=(80, 24)) as pilot:
        app.open_session(entry.id)
        await pilot.pause()
        expected = [time.perf_counter() + 0.01]
        measuring = [""]

        def tick() -> None:
            now = time.perf_counter()
            if measuring[0]:
                late[measuring[0]] = max(late[measuring[0]], now - expected[0])
            expected[0] = now + 0.01

        app.set_interval(0.01, tick)
        for _ in range(repeats):
            for way in ("loop", "thread"):
                await asyncio.sleep(0.05)
                measuring[0] = way
                if way == "loop":
                    app.workspace.save()
                else:
                    await app.writer.save()
                await asyncio.sleep(0.05)  # the tick after a blocked loop records the stall
                measuring[0] = ""
    return late["thread"], late["loop"], entry.path.stat().st_size


async def key_to_redraw(folder: Path, presses: int = 60) -> tuple[float, float]:
    """Median and worst seconds from a movement key to the end of the grid's redraw."""
    from wumpus_tui.factory import make_app
    from wumpus_tui.widgets.world_grid import WorldGrid

    app = make_app(folder, examples_dir=None, replay_autoplay=False)
    times: list[float] = []
    async with app.run_test(size=(80, 24)) as pilot:
        if app.warm_up_thread is not None:  # the warm-up
            await asyncio.to_thread(app.warm_up_thread.join)
        await pilot.press("n", "enter")
        grid = app.screen.query_one(WorldGrid)
        drawn = [0.0]
        original = grid.render_line

        def timed(y: int):
            strip = original(y)
            drawn[0] = time.perf_counter()
            return strip

        grid.render_line = timed  # type: ignore[method-assign]
        for i in range(presses):
            if i % 40 == 39:
                await pilot.press("r")  # stay below the 100-step limit
            key = "right" if i % 2 == 0 else "left"
            drawn[0] = 0.0
            start = time.perf_counter()
            await pilot.press(key)
            await pilot.pause()
            if drawn[0]:
                times.append(drawn[0] - start)
    return statistics.median(times), max(times)


def main() -> None:
    """Run the three measurements and print them against their targets."""
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        app_start, bare = first_frame(root / "first")
        cold, _, cold_seconds = asyncio.run(training_stall(root / "cold", warm=False))
        stall, mean_late, seconds = asyncio.run(training_stall(root / "warm", warm=True))
        # A 16x16 session's stage is ~0.8 MB to encode and write: the App saves it off the
        # event loop (issue 15: the App is the one writer, not its UI thread's stall).
        big, _, big_seconds = asyncio.run(training_stall(root / "big", warm=True, map_name="16x16"))
        # The same 16x16 session (a trained round: its policy and SHAP values) saved once
        # more, as after a game or a rating: through the writer, and on the event loop.
        save_thread, save_loop, save_bytes = asyncio.run(save_stall(root / "big"))
        median_key, worst_key = asyncio.run(key_to_redraw(root / "keys"))
    rows = [
        (
            "first frame (s)",
            app_start,
            FIRST_FRAME_TARGET,
            app_start / FIRST_FRAME_TARGET,
            verdict(app_start <= FIRST_FRAME_TARGET),
        ),
        ("  bare python start (s)", bare, "", app_start / bare, "ratio app/bare"),
        (
            "longest loop stall while training (s)",
            stall,
            STALL_TARGET,
            stall / STALL_TARGET,
            verdict(stall <= STALL_TARGET),
        ),
        ("  mean timer lateness (s)", mean_late, "", "", f"round took {seconds:.2f} s"),
        (
            "  the same, a 16x16 round (s)",
            big,
            STALL_TARGET,
            big / STALL_TARGET,
            f"{verdict(big <= STALL_TARGET)}; {big_seconds:.1f} s",
        ),
        (
            "longest stall saving a 16x16 session (s)",
            save_thread,
            STALL_TARGET,
            save_thread / STALL_TARGET,
            f"{verdict(save_thread <= STALL_TARGET)}; {save_bytes / 1e6:.1f} MB",
        ),
        (
            "  the same save on the event loop (s)",
            save_loop,
            "",
            save_thread / save_loop,
            "ratio writer/on-loop",
        ),
        (
            "  stall if the round starts at launch (s)",
            cold,
            STALL_TARGET,
            cold / STALL_TARGET,
            f"torch import; {cold_seconds:.1f} s",
        ),
        (
            "key -> grid redrawn, median (s)",
            median_key,
            KEY_TARGET,
            median_key / KEY_TARGET,
            verdict(median_key <= KEY_TARGET),
        ),
        (
            "key -> grid redrawn, worst (s)",
            worst_key,
            KEY_TARGET,
            worst_key / KEY_TARGET,
            verdict(worst_key <= KEY_TARGET),
        ),
    ]
    print_table("TUI responsiveness", ("measure", "value", "target", "ratio", "verdict"), rows)


if __name__ == "__main__":
    main()
