"""Ctrl+C or SIGTERM during a parallel experiment: a prompt exit with one line, no worker left
running, and every session file written so far valid (issue 5 review: it used to hang)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from engine.session import SessionStore

LONG_RUN = [
    "experiment",
    "--slip", "0", "0.1", "0.2",
    "--seeds", "0", "1", "2", "3",
    "--rounds", "6",
    "--workers", "2",
    "--episodes", "50",
]  # fmt: skip
"""Long enough (about 20 s) to be surely interrupted mid-run."""


def _group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    return True


@pytest.mark.parametrize(
    ("sig", "to_group", "code", "word"),
    [
        (signal.SIGINT, True, 130, "interrupted"),  # Ctrl+C: the terminal signals the group
        (signal.SIGTERM, False, 143, "terminated"),  # `kill PID`: the main process only
        (signal.SIGTERM, True, 143, "terminated"),  # a supervisor stopping the whole group
    ],
)
def test_interrupt_stops_every_worker_promptly(
    tmp_path: Path, sig: signal.Signals, to_group: bool, code: int, word: str
) -> None:
    sessions = tmp_path / "sessions"
    env = {**os.environ, "PYTHONUNBUFFERED": "1", "WUMPUS_TUI_EXPLAINER": "offline"}
    process = subprocess.Popen(
        [sys.executable, "-m", "wumpus_tui", *LONG_RUN, "--sessions-dir", str(sessions)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=env,
        start_new_session=True,  # its own process group, like a terminal job
    )
    pgid = process.pid
    try:
        deadline = time.monotonic() + 60
        while not sessions.is_dir() or not any(sessions.glob("*.json")):
            assert process.poll() is None, process.communicate()
            assert time.monotonic() < deadline, "no session file after 60 s"
            time.sleep(0.1)
        time.sleep(0.5)  # mid-run: workers busy
        if to_group:
            os.killpg(pgid, sig)
        else:
            os.kill(process.pid, sig)
        _, stderr = process.communicate(timeout=20)
        after = time.monotonic() + 5
        while _group_alive(pgid) and time.monotonic() < after:
            time.sleep(0.1)
        assert not _group_alive(pgid), "a worker process outlived the interrupted run"
    finally:
        if _group_alive(pgid):
            os.killpg(pgid, signal.SIGKILL)
    text = stderr.decode()
    assert process.returncode == code, text
    assert f"wumpus-tui: {word}" in text
    assert "Traceback" not in text
    entries = SessionStore(sessions).list()
    assert entries and all(entry.ok for entry in entries), [e.error for e in entries]
    assert not list(sessions.glob(".*.tmp"))
