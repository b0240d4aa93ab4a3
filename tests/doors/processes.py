"""Which processes a test left: every process whose command line names a folder.

Why by folder: each test's study lives in its own temporary folder, and every door's
process (`study join DIR`, `study serve DIR`, the sshd's children) names it, so a leftover is
found without matching process names.
"""

from __future__ import annotations

import os
import time
from pathlib import Path


def processes_naming(text: str) -> list[tuple[int, str]]:
    """(pid, command line) of every live process whose command line contains `text`."""
    found = []
    me = os.getpid()
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit() or int(entry.name) == me:
            continue
        try:
            raw = (entry / "cmdline").read_bytes()
            state = (entry / "stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if state == "Z":  # a zombie has ended; only its parent's wait is missing
            continue
        command = raw.replace(b"\0", b" ").decode("utf-8", "replace")
        if text in command:
            found.append((int(entry.name), command))
    return found


def wait_for_no_processes(text: str, timeout: float = 10.0) -> list[tuple[int, str]]:
    """Wait up to `timeout` seconds for every process naming `text` to end; those left."""
    deadline = time.monotonic() + timeout
    while True:
        left = processes_naming(text)
        if not left or time.monotonic() > deadline:
            return left
        time.sleep(0.05)


def environment_of(pid: int) -> dict[str, str]:
    """The environment a process started with (Linux; readable by its user or root)."""
    raw = Path(f"/proc/{pid}/environ").read_bytes()
    pairs = (item.split(b"=", 1) for item in raw.split(b"\0") if b"=" in item)
    return {key.decode(): value.decode("utf-8", "replace") for key, value in pairs}
