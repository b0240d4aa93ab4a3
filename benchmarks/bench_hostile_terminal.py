"""Issue 25's process, terminal and markdown figures: how fast the app leaves a vanished
terminal or a SIGTERM, how long a hostile reply takes to draw and how late the event loop is
meanwhile, and how fast a huge evaluation stops when asked.

Targets: gone within 1 s of the hangup or SIGTERM; a hostile reply drawn with the loop never
late by more than 100 ms after the first page (the first page of any reply is drawn at once,
as an ordinary explanation is: its lateness is reported against the example explanation's);
an evaluation of 1,000,000 games stopped within 1 s of the request. The tests check only
the outcomes (gone, saved, bounded, cut), never these times.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import os
import signal
import tempfile
import time
from pathlib import Path

from benchmarks.timing import print_table, verdict

SCREENS = ("home", "game", "results", "interview")


def leaving(screen: str, how: str) -> float:
    """Seconds from the hangup (the pty closed) or SIGTERM to the process being gone."""
    from tests.hostile.test_hostile_terminal import reach

    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        app, _, _ = reach(folder, screen)
        try:
            start = time.perf_counter()
            if how == "hangup":
                app.close_terminal()
            else:
                os.kill(app.pid, signal.SIGTERM)
            app.wait_gone()
            return time.perf_counter() - start
        finally:
            app.kill()


async def drawing(folder: Path, markdown: str) -> tuple[float, float, float, int]:
    """Seconds to the reply fully drawn, the loop's worst lateness after the first page (s),
    seconds from q to the exit, and the blocks drawn."""
    from textual.widgets._markdown import MarkdownBlock

    from tests.tui.conftest import build_app, saved_session
    from wumpus_tui.screens.results import ResultsScreen
    from wumpus_tui.widgets.budgeted_markdown import BudgetedMarkdown

    session = saved_session(folder, rounds=1)
    path = folder / f"{session.id}.json"
    raw = json.loads(path.read_text())
    raw["rounds"][0]["explanation"]["markdown"] = markdown
    path.write_text(json.dumps(raw))
    app = build_app(folder, session=session.id)
    late = [0.0]
    async with app.run_test(size=(100, 30)) as pilot:
        start = time.perf_counter()
        while not isinstance(app.screen, ResultsScreen):
            await asyncio.sleep(0.005)
        shown = app.screen.query_one("#explanation", BudgetedMarkdown)
        await shown.first_drawn.wait()
        expected = [time.perf_counter() + 0.01]

        def tick() -> None:
            now = time.perf_counter()
            late[0] = max(late[0], now - expected[0])
            expected[0] = now + 0.01

        app.set_interval(0.01, tick)
        while not shown.all_drawn.is_set():
            await asyncio.sleep(0.01)
        await pilot.pause()
        drawn = time.perf_counter() - start
        blocks = len(shown.query(MarkdownBlock))
        begin = time.perf_counter()
        await pilot.press("q")
        while app.is_running and app._exit_renderables is None:
            await asyncio.sleep(0.005)
        quit_seconds = time.perf_counter() - begin
    app.close_session()
    return drawn, late[0], quit_seconds, blocks


def evaluation_stop() -> tuple[float, float]:
    """Seconds from a stop request to `Cancelled` (1,000,000 games that never end), and the
    seconds of one step of them (the unit the evaluation checks in)."""
    import numpy as np

    from engine.errors import Cancelled
    from engine.evaluation import evaluate_policy
    from engine.world.config import WorldConfig

    config = WorldConfig(max_steps=100)
    cells = config.world_map.ncells
    policy = np.full((cells, cells), 3, dtype=np.int64)  # up: bumps the top edge for ever
    asked: list[float] = []
    checks: list[float] = []

    def should_stop() -> bool:
        checks.append(time.perf_counter())
        if len(checks) == 3:  # the stop is asked as the third step begins
            asked.append(checks[-1])
        return len(checks) > 3

    with contextlib.suppress(Cancelled):
        evaluate_policy(config, policy, episodes=1_000_000, should_stop=should_stop)
    step = checks[2] - checks[1]
    return time.perf_counter() - asked[0], step


def main() -> None:
    """Measure and print the three tables."""
    rows = []
    for screen in SCREENS:
        seconds = leaving(screen, "hangup")
        rows.append((f"pty closed on {screen} -> gone (s)", seconds, 1.0, verdict(seconds <= 1)))
    for screen in ("game", "interview"):
        seconds = leaving(screen, "sigterm")
        rows.append((f"SIGTERM on {screen} -> gone (s)", seconds, 1.0, verdict(seconds <= 1)))
    print_table("Leaving", ("measure", "value", "target", "verdict"), rows)

    from tests.hostile.test_hostile_terminal_markdown import PAYLOADS

    example = json.loads(
        (Path(__file__).parents[1] / "sessions/example-two-rounds.json").read_text()
    )["rounds"][0]["explanation"]["markdown"]
    payloads = {"the example explanation (baseline)": example, **PAYLOADS}
    rows = []
    base: float | None = None
    for name, markdown in payloads.items():
        with tempfile.TemporaryDirectory() as tmp:
            drawn, late, quit_seconds, blocks = asyncio.run(drawing(Path(tmp), markdown))
        base = drawn if base is None else base
        rows.append(
            (name, blocks, drawn, drawn / base, late * 1000, quit_seconds, verdict(late <= 0.1))
        )
    print_table(
        "Hostile markdown on the results screen (late: the loop's worst, after the first page)",
        ("reply", "blocks", "drawn (s)", "x example", "late (ms)", "q (s)", "late <= 100 ms"),
        rows,
    )

    stopped, step = evaluation_stop()
    print_table(
        "Evaluation of 1,000,000 never-ending games",
        ("measure", "value", "target", "verdict"),
        [
            ("one step of every game (s)", step, "-", "-"),
            ("stop asked -> Cancelled (s)", stopped, 1.0, verdict(stopped <= 1.0)),
        ],
    )


if __name__ == "__main__":
    main()
