"""The study's browser door (issue 26): page open to the code screen, code to the first game,
memory per open tab, and key-to-redraw with eight tabs at once.

Targets: page open to code screen ≤ 2 s and code to first game ≤ 1 s, both warm (the second
time: the first start pays for the disk cache); key-to-redraw ≤ 50 ms for each of 8 tabs at
once, timed once the tabs' apps are idle (each imports the training stack in a thread after
its first frame). The ratio column compares 8 tabs with one tab in the same run. Needs
Chromium and its driver (as tests/doors); without them the page-open row is skipped with the
reason.
"""

from __future__ import annotations

import os
import statistics
import tempfile
import threading
import time
from pathlib import Path

from benchmarks.timing import print_table, verdict

TABS = 8
KEYS = 20


def pss_mb(pid: int) -> float:
    """A process's proportional set size in MB (its share of shared pages counted once)."""
    for line in Path(f"/proc/{pid}/smaps_rollup").read_text().splitlines():
        if line.startswith("Pss:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def cpu_seconds(pid: int) -> float:
    """User and system CPU time a process has used."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def wait_idle(pids: list[int], timeout: float = 120.0) -> None:
    """Until the processes use under 5% of a core for a second: each tab's app imports the
    training stack in a thread after its first frame, and a participant types for minutes
    after that, so keys are timed once it is done."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        before = sum(cpu_seconds(pid) for pid in pids)
        time.sleep(1.0)
        if sum(cpu_seconds(pid) for pid in pids) - before < 0.05 * len(pids):
            return


def wait_spare(served, count: int, timeout: float = 120.0) -> None:
    """Until `count` warm spares have been up (drawn their first frame; the log says so)."""
    deadline = time.monotonic() + timeout
    while len(served.logged_pids("spare door ready")) < count:
        if time.monotonic() > deadline:
            raise RuntimeError("no warm spare was started")
        time.sleep(0.1)


def page_open_seconds(served) -> float | str:
    """Seconds from asking Chromium for the page to the code screen on it (warm: the second
    of two opens, once a spare is up again, as when participants arrive minutes apart)."""
    from tests.doors import browser
    from tests.doors.steps import ASK_CODE

    reason = browser.missing()
    if reason:
        return reason
    with browser.chromium() as driver:
        seconds = []
        for opened in range(2):
            wait_spare(served, opened + 1)
            started = time.perf_counter()
            tab = browser.Tab.open(driver, served.url)
            tab.wait_for(ASK_CODE, timeout=60)
            seconds.append(time.perf_counter() - started)
            tab.close()
            time.sleep(1.0)  # the closed tab's process ends
    return seconds[-1]


def code_to_game_seconds(port: int, code: str) -> float:
    """Seconds from Enter on a code (consent given before) to the first game on screen."""
    from tests.doors.steps import ASK_CODE, GAME
    from tests.doors.ws_tab import WsTab

    tab = WsTab(port)
    try:
        tab.wait_for(ASK_CODE, timeout=60)
        tab.send(code)
        tab.wait_for("•••")
        started = time.perf_counter()
        tab.send("\r")
        tab.wait_for(GAME, timeout=30)
        return time.perf_counter() - started
    finally:
        tab.close()


def key_to_redraw(tabs: list, keys: int) -> list[float]:
    """Each tab types `keys` keys at once with the others (a character, then a backspace,
    into the code field); seconds from each key to the frame that shows it (the field's
    count of masked characters changed: a cursor's blink is not a redraw of the key)."""
    barrier = threading.Barrier(len(tabs))
    latencies: list[float] = []
    lock = threading.Lock()

    def type_into(tab) -> None:
        for i in range(keys):
            tab.pump()  # nothing stale is taken for the redraw
            wanted = 1 if i % 2 == 0 else 0
            barrier.wait()
            started = time.perf_counter()
            tab.send("x" if wanted else "\x7f")  # type one, take it back
            while tab.screen.text.count("•") != wanted:
                if not tab.next_frame(5.0):
                    raise RuntimeError("a tab did not redraw the key")
            with lock:
                latencies.append(time.perf_counter() - started)

    threads = [threading.Thread(target=type_into, args=(tab,)) for tab in tabs]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    return latencies


def main() -> None:
    """Serve a study, measure, print the table."""
    from tests.doors.browser import Served
    from tests.doors.conftest import make_door_study
    from tests.doors.steps import ASK_CODE, CONSENT, GAME
    from tests.doors.ws_tab import WsTab

    with tempfile.TemporaryDirectory(prefix="bench-doors-") as work:
        made = make_door_study(Path(work) / "study", participants=3)
        served = Served(made.folder, Path(work) / "serve.log", max_participants=TABS + 1)
        try:
            opened = page_open_seconds(served)
            # P001 agrees once (cold), then comes back twice: the last is the warm figure.
            first = WsTab(served.port)
            first.wait_for(ASK_CODE, timeout=60)
            first.send(made.codes["P001"])
            first.wait_for("•••")
            first.send("\r")
            first.wait_for(CONSENT, timeout=30)
            first.send("\r")
            first.wait_for(GAME, timeout=60)
            first.close()
            time.sleep(3.0)
            code_to_game = [code_to_game_seconds(served.port, made.codes["P001"])]
            time.sleep(3.0)
            code_to_game.append(code_to_game_seconds(served.port, made.codes["P001"]))
            time.sleep(3.0)

            one = WsTab(served.port)
            one.wait_for(ASK_CODE, timeout=60)
            wait_idle(sorted(served.tab_pids()))
            single = key_to_redraw([one], KEYS)
            tabs = [one] + [WsTab(served.port) for _ in range(TABS - 1)]
            for tab in tabs:
                tab.wait_for(ASK_CODE, timeout=120)
            wait_idle(sorted(served.tab_pids()))
            memory = [pss_mb(pid) for pid in served.tab_pids()]
            eight = key_to_redraw(tabs, KEYS)
            for tab in tabs:
                tab.close()
        finally:
            served.stop()

    single_p95 = statistics.quantiles(single, n=20)[-1]
    eight_p95 = statistics.quantiles(eight, n=20)[-1]
    rows = []
    if isinstance(opened, float):
        rows.append(
            ("page open → code screen (warm)", f"{opened:.2f} s", "≤ 2 s", "", verdict(opened <= 2))
        )
    else:
        rows.append(("page open → code screen", f"skipped: {opened}", "≤ 2 s", "", ""))
    rows += [
        (
            "code → first game (warm)",
            f"{code_to_game[-1]:.2f} s",
            "≤ 1 s",
            f"first {code_to_game[0]:.2f} s",
            verdict(code_to_game[-1] <= 1),
        ),
        (
            "memory per open tab (PSS)",
            f"{statistics.mean(memory):.0f} MB",
            "",
            f"{len(memory)} tabs, max {max(memory):.0f} MB",
            "",
        ),
        ("key → redraw, 1 tab (p95)", f"{single_p95 * 1000:.0f} ms", "", "1.0", ""),
        (
            f"key → redraw, {TABS} tabs at once (p95)",
            f"{eight_p95 * 1000:.0f} ms",
            "≤ 50 ms",
            f"{eight_p95 / single_p95:.1f}",
            verdict(eight_p95 <= 0.05),
        ),
        (
            f"key → redraw, {TABS} tabs at once (max)",
            f"{max(eight) * 1000:.0f} ms",
            "",
            f"{max(eight) / max(single):.1f}",
            "",
        ),
    ]
    print_table("The browser door", ("measure", "value", "target", "ratio / note", "verdict"), rows)


if __name__ == "__main__":
    main()
