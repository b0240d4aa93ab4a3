"""Issue 7, crashes: SIGKILL at random moments of processes that write sessions.

Two writers: a script saving a session demonstration by demonstration (as the app does), and
the headless experiment. Each child reports on stdout/stderr what it has finished; after the
kill every file must parse and hold everything reported, and the session must open again.
"""

from __future__ import annotations

import os
import random
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

from fault_helpers import REPO, Cases, cli_env

from engine.session import SessionStore
from engine.session.storage import temporary_path
from engine.stages import PIPELINE_STAGES

# Creates a session, then gives one simulated demonstration after another, saving after each
# and printing its id once the save has returned. Odd seeds get a slow disk (chunked writes with
# pauses), so that kills land inside a write as well as between writes.
SAVER = """
import os, random, sys, time
from engine.session import SessionStore, Storage
from engine.simulation import simulate_demonstrations

seed = int(sys.argv[2])
rng = random.Random(seed)


class SlowDisk(Storage):
    def write_new(self, path, data):
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
        try:
            for start in range(0, len(data), 4096):
                os.write(fd, data[start : start + 4096])
                time.sleep(rng.uniform(0, 0.002))
            os.fsync(fd)
        finally:
            os.close(fd)


store = SessionStore(sys.argv[1], storage=SlowDisk() if seed % 2 else None)
handle = store.create("Crash test")
config = handle.session.world.to_config()
print("ready", handle.session.id, flush=True)
index = 0
while True:
    [demo] = simulate_demonstrations(config, "naive", 1, seed * 1000 + index, first_index=index)
    handle.session = handle.session.changed(demonstrations=[*handle.session.demonstrations, demo])
    handle.save()
    print("saved", demo.id, flush=True)
    index += 1
    time.sleep(rng.uniform(0, 0.03))
"""


def test_sigkill_while_saving_demonstrations(tmp_path: Path, cases: Cases) -> None:
    rng = random.Random(2025)
    mid_write = 0
    for run in range(cases(4, 40)):
        folder = tmp_path / f"run{run}"
        child = subprocess.Popen(
            [sys.executable, "-c", SAVER, str(folder), str(run)],
            cwd=REPO,
            env=cli_env(),
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        reported: list[str] = []
        try:
            ready = child.stdout.readline().split()
            assert ready[:1] == ["ready"], child.stderr.read()
            session_id = ready[1]
            deadline = time.monotonic() + rng.uniform(0.05, 1.0)
            lines = _reader(child.stdout, reported)
            while time.monotonic() < deadline and child.poll() is None:
                time.sleep(0.005)
        finally:
            os.kill(child.pid, signal.SIGKILL)
            child.wait(timeout=10)
            lines.join(5)
            child.stderr.close()
        assert child.returncode == -signal.SIGKILL
        ids = [line.split()[1] for line in reported if line.startswith("saved ")]
        mid_write += temporary_path(folder / f"{session_id}.json").exists()
        entries = SessionStore(folder).list()
        assert [entry.id for entry in entries] == [session_id], entries
        assert entries[0].ok, entries[0].error
        with SessionStore(folder).open(session_id) as handle:  # resumes; clears leftovers
            saved = [demo.id for demo in handle.session.demonstrations]
            assert saved[: len(ids)] == ids, (ids, saved)  # nothing reported was lost
            assert len(saved) <= len(ids) + 1  # at most the one being reported
            assert saved == [f"d{i:03d}" for i in range(len(saved))]
            handle.save()  # the store is usable after the crash
        assert not temporary_path(folder / f"{session_id}.json").exists()
    assert mid_write >= (1 if cases.soak else 0)


def _reader(stream: object, into: list[str]) -> threading.Thread:
    """Collect the child's stdout lines as they come (until it dies)."""

    def read() -> None:
        for line in stream:  # type: ignore[attr-defined]
            into.append(line.strip())

    thread = threading.Thread(target=read, daemon=True)
    thread.start()
    return thread


DONE = re.compile(r"slip (\S+) seed (\d+): round (\d+)/\d+ done")


def test_sigkill_during_the_headless_experiment(tmp_path: Path, cases: Cases) -> None:
    rng = random.Random(7)
    slips = ["0", "0.1"] if cases.soak else ["0"]
    kill_after = [2.0, rng.uniform(3.0, 7.0)]
    kill_after += [rng.uniform(1.0, 12.0) for _ in range(cases(0, 6))]
    stages = [stage.value for stage in PIPELINE_STAGES]
    for run, seconds in enumerate(kill_after):
        folder = tmp_path / f"run{run}"
        args = ["experiment", "--sessions-dir", str(folder), "--slip", *slips, "--rounds", "1"]
        args += ["--episodes", "20", "--workers", str(len(slips)), "--seed", str(run)]
        child = subprocess.Popen(
            [sys.executable, "-m", "wumpus_tui", *args],
            cwd=REPO,
            env=cli_env(),
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
            start_new_session=True,  # the kill reaches the worker processes too
        )
        reported: list[str] = []
        lines = _reader(child.stderr, reported)
        time.sleep(seconds)
        os.killpg(child.pid, signal.SIGKILL)
        child.wait(timeout=10)
        lines.join(5)
        done = {(m[1], int(m[2]), int(m[3])) for m in map(DONE.search, reported) if m}
        entries = SessionStore(folder).list()
        assert all(entry.ok for entry in entries), [e.error for e in entries]
        found = set()
        for entry in entries:
            session = SessionStore(folder).load(entry.id)
            for record in session.rounds:
                assert record.stages_done == stages[: len(record.stages_done)]
                if record.evaluation is not None:
                    found.add((f"{session.world.slip:g}", session.loop.seed, record.index))
        assert done <= found, (done, found, reported)
        assert not any("Traceback" in line for line in reported), reported
