"""Hostile servers and files (issue 12): how long a server can hold a round, the peak memory
of the worst reply and the worst file, and the time to list 10,000 session files.

Hold times use the default bounds (20 s per request, 60 s per explanation) against a server
that sends one byte every 5 s and one that never ends its chunked reply. Memory is the peak
resident set (VmHWM) of a child process, against the same child's peak before the attack
(the baseline of the same run). `python -m benchmarks.run hostile` (about 4 minutes, mostly idle).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from benchmarks.timing import print_table

REPO = Path(__file__).resolve().parents[1]

HWM = """
def hwm():  # peak resident set in KB (ru_maxrss survives exec from a big parent: not used)
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1])
"""

EXPLAIN = (
    HWM
    + """
import sys, time
mode, api = sys.argv[1], sys.argv[2]
from engine.explanation import ExplainerSettings, make_explainer
from tests.engine.explanation.explanation_helpers import make_context
import google.genai, openai, httpx2
from tests.hostile.hostile_server import HostileServer, gzip_bomb, hostile
bomb = gzip_bomb(1 << 30) if mode == "bomb" else b""
print("WIRE", len(bomb), flush=True)
base = hwm()
if mode != "none":
    server = HostileServer(mode, api=api, interval=float(sys.argv[3]), bomb=bomb)
    with hostile(server):
        env = {"WUMPUS_TUI_EXPLAINER": api, "GEMINI_API_KEY": "k" * 20,
               "WUMPUS_TUI_GEMINI_BASE_URL": server.url,
               "WUMPUS_TUI_OPENAI_BASE_URL": server.url + "/v1"}
        start = time.monotonic()
        result = make_explainer(ExplainerSettings.from_env(env)).explain(make_context())
        print("HELD", time.monotonic() - start, flush=True)
        print("CHECK", result.checks[0].message[:90], flush=True)
peak = hwm()
print("RSS", base, peak, flush=True)
"""
)

LIST = (
    HWM
    + """
import sys, time
from engine.session import SessionStore
store = SessionStore(sys.argv[1])
base = hwm()
start = time.perf_counter()
entries = store.list()
listed = time.perf_counter() - start
start = time.perf_counter()
store.list()
again = time.perf_counter() - start
opened = 0.0
if len(sys.argv) > 2:
    start = time.perf_counter()
    try:
        store.load(__import__("pathlib").Path(sys.argv[2]))
    except Exception as error:
        print("ERROR", str(error)[:100])
    opened = time.perf_counter() - start
peak = hwm()
print("LIST", len(entries), listed, again, opened, base, peak, flush=True)
"""
)


def child(code: str, *args: str) -> dict[str, list[str]]:
    """Run `code` in a child Python (the repository on its path); its tagged output lines."""
    env = {**os.environ, "PYTHONPATH": str(REPO), "OMP_NUM_THREADS": "1"}
    out = subprocess.run(
        [sys.executable, "-c", code, *args],
        capture_output=True,
        text=True,
        env=env,
        cwd=REPO,
        timeout=600,
    ).stdout
    return {line.split(" ", 1)[0]: line.split(" ", 1)[1].split(" ") for line in out.splitlines()}


def hold_times() -> list[list[object]]:
    """Seconds a drip / endless server held one explanation, with the default bounds."""
    rows = []
    for mode, api, interval in (
        ("drip", "openai", "5"),
        ("drip", "gemini", "5"),
        ("chunked", "openai", "0.5"),
    ):
        out = child(EXPLAIN, mode, api, interval)
        rows.append([f"{mode} ({api})", float(out["HELD"][0]), " ".join(out["CHECK"])[:60]])
    return rows


def reply_memory() -> list[list[object]]:
    """Peak RSS (MB) of a child explaining against a 1 GB gzip bomb and a 5 MB reply."""
    base = child(EXPLAIN, "none", "openai", "0")
    rows = [["imports only", 0, int(base["RSS"][1]) / 1024, ""]]
    for mode in ("bomb", "flood"):
        for api in ("openai", "gemini"):
            out = child(EXPLAIN, mode, api, "0")
            rss_before, rss_peak = (int(v) / 1024 for v in out["RSS"])
            wire = int(out["WIRE"][0]) if mode == "bomb" else 5 << 20
            rows.append([f"{mode} ({api})", wire, rss_peak, f"{rss_peak - rss_before:+.1f}"])
    return rows


def big_session(path: Path, limit: int) -> None:
    """A valid session file just under `limit` bytes (copies of its longest game: each one a
    game the world could have played, which loading checks)."""
    from tests.faults.fault_helpers import sample_bytes

    raw = json.loads(sample_bytes(8, 0))
    demo = max(raw["demonstrations"], key=lambda game: len(game["steps"]))
    size = len(json.dumps(raw))
    one = len(json.dumps(demo, indent=1)) + 2
    count = int((limit - size) / one)
    while True:
        raw["demonstrations"] = [{**demo, "id": f"d{i:05d}"} for i in range(count)]
        data = (json.dumps(raw, indent=1) + "\n").encode()
        if len(data) <= limit:
            break
        count = int(count * limit / len(data) * 0.995)
    path.write_bytes(data)


def file_memory(folder: Path) -> list[list[object]]:
    """Listing and opening the worst files: a sparse 3 GB file and the largest accepted one."""
    from engine.file_limits import MAX_SESSION_FILE_BYTES

    rows = []
    sparse = folder / "sparse.json"
    with sparse.open("wb") as handle:
        handle.truncate(3 << 30)
    largest = folder / "largest.json"
    big_session(largest, MAX_SESSION_FILE_BYTES)
    for path in (sparse, largest):
        only = folder / path.stem
        only.mkdir()
        os.replace(path, only / path.name)
        out = child(LIST, str(only), str(only / path.name))["LIST"]
        size = (only / path.name).stat().st_size
        base, peak = int(out[4]) / 1024, int(out[5]) / 1024
        rows.append(
            [path.name, size / 1e6, float(out[1]), float(out[3]), peak, f"{peak - base:+.0f}"]
        )
    return rows


def listing(folder: Path, count: int = 10_000) -> list[list[object]]:
    """Time to list `count` small valid session files (first listing, then the cached one)."""
    from tests.faults.fault_helpers import sample_bytes

    raw = json.loads(sample_bytes(4, 1))
    for i in range(count):
        raw["id"], raw["name"] = f"s{i:05d}", f"Session {i}"
        (folder / f"s{i:05d}.json").write_text(json.dumps(raw))
    start = time.perf_counter()
    for path in folder.iterdir():  # the baseline of this run: only reading and parsing JSON
        json.loads(path.read_bytes())
    baseline = time.perf_counter() - start
    out = child(LIST, str(folder))["LIST"]
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    start = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "wumpus_tui", "sessions", "--sessions-dir", str(folder)],
        capture_output=True,
        env=env,
        cwd=REPO,
        check=True,
    )
    cli = time.perf_counter() - start
    listed = float(out[1])
    return [[count, baseline, listed, f"{listed / baseline:.1f}x", float(out[2]), cli]]


def main() -> None:
    """Print the four tables."""
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "many"
        folder.mkdir()
        print_table(
            "10,000 session files (seconds)",
            ["files", "json.loads only", "store.list()", "ratio", "again (cached)", "`sessions`"],
            listing(folder),
        )
        files = Path(tmp) / "files"
        files.mkdir()
        print_table(
            "worst files (a child process)",
            ["file", "MB", "list s", "open s", "peak RSS MB", "over imports MB"],
            file_memory(files),
        )
    print_table(
        "worst replies (a child process; bomb: 1 GB decoded)",
        ["reply", "bytes on the wire", "peak RSS MB", "over imports MB"],
        reply_memory(),
    )
    print_table(
        "longest hold of one explanation (default bounds: 20 s a request, 60 s in all)",
        ["server", "held s", "check shown"],
        hold_times(),
    )


if __name__ == "__main__":
    main()
