"""Ctrl+C during `experiment --cluster ray`: a prompt exit, only complete session files (the
driver writes a session only once its task has finished), and no Ray process left behind."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from engine.session import SessionStore

pytest.importorskip("ray", reason="Ray is not installed (pip install 'wumpus-tui[cluster]')")

RUN = [
    "experiment",
    "--slip", "0", "0.1",
    "--seeds", "0", "1", "2", "3",
    "--rounds", "3",
    "--workers", "2",
    "--episodes", "50",
    "--cluster", "ray",
]  # fmt: skip


def _ray_processes(temp_dir: str) -> list[str]:
    """The processes of the Ray whose files live under `temp_dir` (its own temp folder)."""
    out = subprocess.run(["ps", "-eww", "-o", "pid,args"], capture_output=True, text=True).stdout
    return [line for line in out.splitlines() if temp_dir in line]


def test_interrupting_a_ray_run_keeps_only_complete_sessions(tmp_path: Path) -> None:
    sessions = tmp_path / "sessions"
    # A short private temp folder: Ray's socket paths must stay under the 107-byte limit.
    temp_dir = tempfile.mkdtemp(prefix="wr", dir="/tmp")
    env = {
        **os.environ,
        "PYTHONUNBUFFERED": "1",
        "WUMPUS_TUI_EXPLAINER": "offline",
        "RAY_TMPDIR": temp_dir,
    }
    process = subprocess.Popen(
        [sys.executable, "-m", "wumpus_tui", *RUN, "--sessions-dir", str(sessions)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=env,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 180
        while not sessions.is_dir() or not any(sessions.glob("*.json")):
            assert process.poll() is None, process.communicate()
            assert time.monotonic() < deadline, "no session file after 180 s"
            time.sleep(0.2)
        assert _ray_processes(temp_dir), "the run's Ray is not under its RAY_TMPDIR"
        os.killpg(process.pid, signal.SIGINT)  # Ctrl+C reaches the terminal's group
        _, stderr = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
    text = stderr.decode()
    assert process.returncode == 130, text
    assert "wumpus-tui: interrupted" in text
    assert "Traceback" not in text
    gone = time.monotonic() + 20
    while _ray_processes(temp_dir) and time.monotonic() < gone:
        time.sleep(0.2)
    assert not _ray_processes(temp_dir), "a Ray process outlived the interrupted run"
    store = SessionStore(sessions)
    entries = store.list()
    assert entries and all(entry.ok for entry in entries), [e.error for e in entries]
    assert len(entries) < 8, "interrupted before the end: some sessions were never written"
    for entry in entries:  # written whole: the last round trained marked finished (a
        session = store.load(entry.path)  # person told the agent is at its best stops early)
        assert 1 <= len(session.rounds) <= 4
        assert session.rounds[-1].choice == "finish"
        assert all(r.evaluation is not None for r in session.rounds)
