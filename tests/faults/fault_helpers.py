"""Helpers of the fault campaign (issue 7): case counts, sample sessions, snapshots, the CLI.

Every attack checks the same few promises (a clean error, no traceback, nothing changed on
disk, nothing lost), so the checks live here once and each test file only says what it breaks.
"""

from __future__ import annotations

import errno
import functools
import os
import stat
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

from engine.session import Session, SessionStore, Storage, WorldSettings

SECRET = "sk-test-SECRET-1234567890"
"""A recognisable fake API key: it must appear in no file, log, output or error text."""

REPO = Path(__file__).resolve().parents[2]


@dataclass(frozen=True)
class Cases:
    """Case counts for the default run and for `--soak`."""

    soak: bool

    def __call__(self, default: int, soak: int) -> int:
        """`soak` cases with `--soak`, else `default`."""
        return soak if self.soak else default


@functools.lru_cache(maxsize=8)
def sample_bytes(demonstrations: int = 4, rounds: int = 1) -> bytes:
    """The file of a valid session: simulated demonstrations and `rounds` filled rounds."""
    from tests.tui.fakes import add_demonstrations, fill_round

    store = SessionStore(Path("/nonexistent-folder-for-ids"))
    session = store.new_session("Fault sample Ünïcødé ✓", world=WorldSettings(slip=0.1))
    session = session.changed(created_at="2025-01-01T09:00:00+00:00")
    session = add_demonstrations(session, max(demonstrations, 1), 0)
    for index in range(rounds):
        if index:
            session = session.with_round_changes(index - 1, choice="correct")
            session = add_demonstrations(session, 5, index, seed=index)
        session = fill_round(session, index)
    return session.to_json_bytes()


def sample_session(demonstrations: int = 4, rounds: int = 1) -> Session:
    """A fresh copy of the session of `sample_bytes`."""
    from engine.session.codec import decode_session

    return decode_session(sample_bytes(demonstrations, rounds))


Snapshot = dict[str, tuple[str, bytes, int, int]]
"""relative path → (kind, content or link target, mtime_ns, mode), symlinks not followed."""


def snapshot(folder: Path) -> Snapshot:
    """Everything under `folder`: kind, bytes (or link target), mtime in ns and mode."""
    out: Snapshot = {}
    if not folder.exists():
        return out
    for root, dirs, files in os.walk(folder):
        for name in dirs + files:
            path = Path(root) / name
            info = path.lstat()
            rel = str(path.relative_to(folder))
            if stat.S_ISLNK(info.st_mode):
                out[rel] = ("link", os.readlink(path).encode(), info.st_mtime_ns, info.st_mode)
            elif stat.S_ISREG(info.st_mode):
                data = path.read_bytes()
                out[rel] = ("file", data, info.st_mtime_ns, info.st_mode)
            else:
                out[rel] = ("other", b"", info.st_mtime_ns, info.st_mode)
    return out


def assert_unchanged(before: Snapshot, after: Snapshot, *, allow_new_locks: bool = True) -> None:
    """Every entry of `before` is in `after` byte for byte with its mtime; only locks are new."""
    for rel, entry in before.items():
        assert rel in after, f"{rel} disappeared"
        kind, data, mtime, mode = entry
        assert after[rel][0] == kind, f"{rel} changed kind"
        if kind != "other":  # a folder's mtime changes when a lock file appears in it
            assert after[rel][1] == data, f"{rel} changed content"
            assert after[rel][2] == mtime, f"{rel} changed mtime"
        assert after[rel][3] == mode, f"{rel} changed mode"
    new = set(after) - set(before)
    if allow_new_locks:
        new = {rel for rel in new if not rel.endswith(".lock")}
    assert not new, f"new files appeared: {sorted(new)}"


class FaultyStorage(Storage):
    """Storage whose operations fail with `errno` while `failing` names them.

    `failing` is a set of operation names ("read_bytes", "write_new", "chmod", "replace",
    "fsync_dir", "make_dirs", "remove", "list_names", "mtime"); empty it to heal the disk.
    A failing `write_new` first writes half the data, like a disk that fills up mid-write.
    """

    def __init__(self, failing: set[str] | None = None, code: int = errno.ENOSPC) -> None:
        self.failing = set(failing or ())
        self.code = code
        self.failures = 0

    def _check(self, operation: str) -> None:
        if operation in self.failing:
            self.failures += 1
            raise OSError(self.code, os.strerror(self.code))

    def read_bytes(self, path: Path) -> bytes:
        self._check("read_bytes")
        return super().read_bytes(path)

    def write_new(self, path: Path, data: bytes) -> None:
        if "write_new" in self.failing:
            super().write_new(path, data[: len(data) // 2])
        self._check("write_new")
        super().write_new(path, data)

    def chmod(self, path: Path, mode: int) -> None:
        self._check("chmod")
        super().chmod(path, mode)

    def replace(self, source: Path, target: Path) -> None:
        self._check("replace")
        super().replace(source, target)

    def fsync_dir(self, folder: Path) -> None:
        self._check("fsync_dir")
        super().fsync_dir(folder)

    def make_dirs(self, folder: Path) -> None:
        self._check("make_dirs")
        super().make_dirs(folder)


def cli_env(**extra: str) -> dict[str, str]:
    """The environment of a CLI child: no proxies, no real keys, no colour, UTF-8."""
    env = {
        key: value
        for key, value in os.environ.items()
        if not key.upper().endswith(("_PROXY", "API_KEY")) and not key.startswith("WUMPUS_TUI_")
    }
    env.update({"PYTHONIOENCODING": "utf-8", "NO_COLOR": "1", "TERM": "dumb"})
    env.update(extra)
    return env


def run_cli(*args: str, timeout: float = 60.0, **env: str) -> subprocess.CompletedProcess[str]:
    """Run the real `wumpus-tui` in a child process (stdin closed), its output captured."""
    return subprocess.run(
        [sys.executable, "-m", "wumpus_tui", *args],
        cwd=REPO,
        env=cli_env(**env),
        stdin=subprocess.DEVNULL,
        capture_output=True,
        text=True,
        errors="replace",
        timeout=timeout,
    )


def assert_clean_failure(result: subprocess.CompletedProcess[str]) -> str:
    """Non-zero exit, no traceback, exactly one `wumpus-tui: error: ...` line; returns it."""
    assert result.returncode != 0, result
    assert "Traceback" not in result.stderr and "Traceback" not in result.stdout, result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("wumpus-tui: error: "), lines[0]
    assert "\x1b" not in result.stdout, "a terminal app started"
    return lines[0]
