"""The session lock where `fcntl` does not exist: `engine.session` and `engine.loop` still
import, and the lock still keeps a second holder out (in the process and in another one)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

# Run in a fresh interpreter: `sys.modules["fcntl"] = None` makes `import fcntl` fail there
# as it does on Windows, without touching this test process.
HIDE_FCNTL = """
import sys
sys.modules["fcntl"] = None
{fake_msvcrt}
import engine.session, engine.loop
from engine.session import SessionLock, SessionLockedError
from engine.session.lock_backend import lock_kind
"""

# The standard library takes a module named msvcrt for Windows (subprocess, multiprocessing):
# import those first, so only the lock sees the fake.
FAKE_MSVCRT = """
import types, os, subprocess, multiprocessing.heap, multiprocessing.util
calls = []
locked_ranges = set()
fake = types.ModuleType("msvcrt")
fake.LK_NBLCK, fake.LK_UNLCK = 2, 0
def locking(fd, mode, nbytes):
    key = (os.fstat(fd).st_ino, os.lseek(fd, 0, os.SEEK_CUR))
    calls.append((mode, nbytes, key[1]))
    if mode == fake.LK_NBLCK:
        if key in locked_ranges:
            raise PermissionError(13, "locked")
        locked_ranges.add(key)
    else:
        locked_ranges.discard(key)
fake.locking = locking
sys.modules["msvcrt"] = fake
"""

IN_PROCESS = """
import json
path = sys.argv[1]
first = SessionLock(path).acquire()
try:
    SessionLock(path).acquire()
    refused = None
except SessionLockedError as error:
    refused = error.pid
first.release()
with SessionLock(path) as again:
    held = again.held
print(json.dumps({"kind": lock_kind(), "refused_pid": refused, "pid": os.getpid(),
                  "held_again": held, "fcntl": sys.modules.get("fcntl") is not None}))
"""

HOLDER = """
import time
lock = SessionLock(sys.argv[1]).acquire()
print(lock_kind(), flush=True)
time.sleep(60)
"""

TRY = """
import json
try:
    with SessionLock(sys.argv[1]):
        print(json.dumps({"locked": True}))
except SessionLockedError as error:
    print(json.dumps({"locked": False, "pid": error.pid}))
"""


def _run(code: str, *args: str) -> dict:
    done = subprocess.run(
        [sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_without_fcntl_the_marker_lock_excludes_a_second_lock(tmp_path: Path) -> None:
    code = HIDE_FCNTL.format(fake_msvcrt="import os") + IN_PROCESS
    result = _run(code, str(tmp_path / "s-1.json"))
    assert result == {
        "kind": "marker",
        "refused_pid": result["pid"],
        "pid": result["pid"],
        "held_again": True,
        "fcntl": False,
    }
    assert not (tmp_path / "s-1.lock.held").exists()  # released on exit


def test_with_msvcrt_the_lock_is_taken_and_released_through_it(tmp_path: Path) -> None:
    code = (
        HIDE_FCNTL.format(fake_msvcrt=FAKE_MSVCRT)
        + IN_PROCESS
        + "\nprint(json.dumps({'calls': calls}))"
    )
    done = subprocess.run(
        [sys.executable, "-c", code, str(tmp_path / "s-1.json")],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 0, done.stderr
    first, second = (json.loads(line) for line in done.stdout.strip().splitlines()[-2:])
    assert first["kind"] == "msvcrt"
    assert first["refused_pid"] == first["pid"]  # the pid stays readable beside the lock
    modes = [mode for mode, _n, _offset in second["calls"]]
    assert modes == [2, 2, 0, 2, 0]  # take, refused, release, take again, release
    assert {n for _m, n, _o in second["calls"]} == {1}


def test_without_fcntl_another_process_is_refused_until_the_holder_dies(tmp_path: Path) -> None:
    path = str(tmp_path / "s-1.json")
    prelude = HIDE_FCNTL.format(fake_msvcrt="import os")
    holder = subprocess.Popen(
        [sys.executable, "-c", prelude + HOLDER, path],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout.readline().strip() == "marker", holder.stderr.read()
        assert _run(prelude + TRY, path) == {"locked": False, "pid": holder.pid}
    finally:
        os.kill(holder.pid, signal.SIGKILL)
        holder.wait(timeout=10)
        holder.stdout.close()
        holder.stderr.close()
    # The killed holder left its marker behind; its pid is gone, so the marker is stale.
    assert (tmp_path / "s-1.lock.held").exists()
    assert _run(prelude + TRY, path) == {"locked": True}


@pytest.mark.parametrize("module", ["engine.session", "engine.loop"])
def test_the_packages_import_without_fcntl(module: str) -> None:
    code = f"import sys\nsys.modules['fcntl'] = None\nimport {module}\nprint('{{}}')"
    assert _run(code) == {}
