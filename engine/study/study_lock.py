"""The study's lock: one exclusive OS lock on `study.lock`, shared by every process.

Adds, consent answers and the wrong-code count change files that several processes (the
researcher's `study add`, every participant's door) read and write; each change re-reads
its file under this lock and writes it atomically before letting go. Unlike a session's
lock it waits (briefly) instead of refusing: the other holder is done in milliseconds.
It is the session lock's OS mechanism (`engine.session.lock_backend`), so it is released
by the OS when its holder dies.
"""

from __future__ import annotations

import contextlib
import errno
import os
import time
from pathlib import Path
from types import TracebackType

from engine.session.lock_backend import lock_exclusive, unlock
from engine.study.errors import StudyError

LOCK_NAME = "study.lock"
"""The lock file in the study folder."""

LOCK_TIMEOUT = 30.0
"""Longest wait for the lock before giving up with a clear error."""

_POLL = 0.005


class StudyLock:
    """The exclusive lock on a study folder; a context manager that waits for it."""

    def __init__(self, folder: Path, *, timeout: float = LOCK_TIMEOUT) -> None:
        self.path = Path(folder) / LOCK_NAME
        self.timeout = timeout
        self._fd: int | None = None

    def acquire(self) -> StudyLock:
        """Wait for the lock (up to `timeout` seconds); `StudyError` if it cannot be had."""
        fd = self._open()
        deadline = time.monotonic() + self.timeout
        while True:
            try:
                lock_exclusive(fd, self.path)
                break
            except OSError as error:
                if time.monotonic() >= deadline:
                    os.close(fd)
                    raise StudyError(
                        f"is held by another program for over {self.timeout:g} s "
                        f"({error.strerror or error})",
                        path=self.path,
                    ) from error
                time.sleep(_POLL)
        self._fd = fd
        return self

    def _open(self) -> int:
        """The lock file's descriptor: read-write, or read-only on a read-only folder (an
        OS lock needs no write access, and a read-only study can still be read safely)."""
        flags = os.O_CLOEXEC | getattr(os, "O_NOFOLLOW", 0)
        try:
            return os.open(self.path, os.O_RDWR | os.O_CREAT | flags, 0o600)
        except OSError as error:
            if error.errno in (errno.EROFS, errno.EACCES, errno.EPERM):
                with contextlib.suppress(OSError):
                    return os.open(self.path, os.O_RDONLY | flags)
            raise StudyError(
                f"cannot be created ({error.strerror or error}); is the study folder writable?",
                path=self.path,
            ) from error

    def release(self) -> None:
        """Give the lock up (idempotent)."""
        if self._fd is None:
            return
        fd, self._fd = self._fd, None
        unlock(fd, self.path)
        os.close(fd)

    def __enter__(self) -> StudyLock:
        return self.acquire()

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.release()
