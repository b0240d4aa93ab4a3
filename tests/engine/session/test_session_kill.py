"""SIGKILL while saving leaves the previous or the new file, never a broken one."""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

from conftest import make_session

from engine.session import SessionStore
from engine.session.storage import temporary_path

# Saves a big session over and over, alternating between two sizes so a mixed or cut-off file
# could not pass for a good one; prints "ready" once the first save of this run is done. Its
# disk is slow (small chunks with pauses). With a gate (argv[4] = a generation number), the
# save of that generation prints "mid-write" after its first chunk and waits for ever: the
# test kills it there, an event rather than a guess at the time (issue 13: a timed kill landed
# between writes about 1 run in 9).
SAVER = """
import os
import sys
import time
from pathlib import Path

from engine.session import SessionStore, Storage

GATE = int(sys.argv[4])
generation = 0


class SlowDisk(Storage):
    def write_new(self, path, data):
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
        try:
            for start in range(0, len(data), 16384):
                os.write(fd, data[start : start + 16384])
                if generation == GATE:
                    print("mid-write", flush=True)
                    sys.stdin.readline()  # blocks until killed
                time.sleep(0.004)
            os.fsync(fd)
        finally:
            os.close(fd)


store = SessionStore(sys.argv[1], storage=SlowDisk())
handle = store.open(sys.argv[2])
demos = SessionStore(sys.argv[1]).load(Path(sys.argv[3])).demonstrations
while True:
    generation += 1
    kept = demos if generation % 2 else demos[: len(demos) // 2]
    handle.session = handle.session.changed(name=f"gen {generation} with {len(kept)}")
    handle.session = handle.session.changed(demonstrations=kept)
    handle.save()
    if generation == 1:
        print("ready", flush=True)
"""

RUNS = 5


def test_sigkill_during_saves_never_leaves_a_broken_file(tmp_path: Path) -> None:
    folder = tmp_path / "sessions"
    store = SessionStore(folder)
    session = make_session(60, rounds=0, steps=100, session_id="big-000001")
    path = store.save(session)
    template = store.save(session, path=tmp_path / "template.json")
    rng = random.Random(20250101)
    names_seen: set[str] = set()
    mid_write = 0  # runs killed while the temporary file was being written
    for run in range(RUNS):
        # Runs 0..3 are killed mid-write at generation 2..5 (the last good file is then
        # generation 1..4); the last run at a random moment (between writes, at a rename).
        gate = run + 2 if run < RUNS - 1 else 0
        child = subprocess.Popen(
            [sys.executable, "-c", SAVER, str(folder), session.id, str(template), str(gate)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        try:
            line = child.stdout.readline()
            assert line.strip() == "ready", child.stderr.read()
            if gate:
                assert child.stdout.readline().strip() == "mid-write", child.stderr.read()
            else:
                time.sleep(rng.uniform(0.0, 0.5))
        finally:
            os.kill(child.pid, signal.SIGKILL)
            child.wait(timeout=10)
            child.stdin.close()
            child.stdout.close()
            child.stderr.close()
        assert child.returncode == -signal.SIGKILL

        entries = SessionStore(folder).list()
        assert [entry.path for entry in entries] == [path], entries
        assert entries[0].ok, entries[0].error
        assert all(not name.endswith(".tmp") for name in (e.path.name for e in entries))
        loaded = SessionStore(folder).load(session.id)
        assert loaded.name.startswith("gen ")
        expected = int(loaded.name.split()[-1])
        assert expected in (60, 30)
        assert loaded.demonstrations == session.demonstrations[:expected]
        names_seen.add(loaded.name)
        if gate:
            assert loaded.name.startswith(f"gen {gate - 1} ")  # the previous save, whole
            assert temporary_path(path).exists()  # killed in the middle of writing it
        mid_write += temporary_path(path).exists()
        assert sorted(p.name for p in folder.glob("*.json")) == [path.name]
    assert len(names_seen) >= RUNS - 1  # the saves really happened, run after run
    assert mid_write >= RUNS - 1  # every gated kill landed mid-write
    with store.open(session.id):  # opening clears a killed save's leftover
        assert not temporary_path(path).exists()
