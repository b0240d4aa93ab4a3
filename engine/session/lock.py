"""One process per session: an exclusive `flock` on the sidecar file `<id>.lock`.

A lock on the session file itself would be lost at each atomic rename, and a PID file goes
stale when a process is killed; an flock is released by the OS when its holder dies. The
holder writes its pid into the lock file only so that the refusal can name it.

Where `fcntl` does not exist (Windows) the same lock is taken with `msvcrt.locking` on one
byte of the lock file (also released by the OS when the process dies); where neither exists,
an exclusive-create marker file stands in (see `engine.session.lock_backend`).
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path
from types import TracebackType

from engine.session.errors import SessionError, SessionLockedError
from engine.session.lock_backend import lock_exclusive, unlock
from engine.session.storage import FILE_MODE

# Windows has no O_NOFOLLOW (nor symlinks an ordinary user makes); 0 leaves the flag out there.
_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)


_ATTEMPTS = 5
"""Opens of a lock file removed by its last holder before `acquire` gives up (one suffices
unless other processes keep taking and removing it)."""


def lock_path(session_path: Path) -> Path:
    """The sidecar lock file of a session file: `<folder>/<stem>.lock`."""
    return session_path.with_name(f"{session_path.stem}.lock")


class SessionLock:
    """An exclusive, non-blocking lock on one session; a context manager.

    Two `SessionLock`s on the same session exclude each other even within one process
    (flock locks belong to open file descriptions), so two windows of one app are refused too.
    """

    def __init__(self, session_path: Path, session_id: str | None = None) -> None:
        self.path = lock_path(Path(session_path))
        self.session_id = session_id or Path(session_path).stem
        self._fd: int | None = None

    @property
    def held(self) -> bool:
        """True while this object holds the lock."""
        return self._fd is not None

    def acquire(self) -> SessionLock:
        """Take the lock, or raise `SessionLockedError` naming the holder's pid.

        The lock is on the file the path names once it is held: a holder that was done may
        have removed the lock file between this process's open and its lock (`release(
        remove=True)`), leaving this process locking a file nobody else will open; then it
        opens the path again.
        """
        if self._fd is not None:
            return self
        for _attempt in range(_ATTEMPTS):
            fd = self._open()
            try:
                lock_exclusive(fd, self.path)
            except OSError as error:
                pid = _read_pid(fd)
                os.close(fd)
                raise SessionLockedError(self.session_id, path=self.path, pid=pid) from error
            if _names(self.path, fd):
                break
            unlock(fd, self.path)
            os.close(fd)
        else:
            raise SessionError(
                f"the lock file {self.path.name} keeps being replaced; try again", path=self.path
            )
        with contextlib.suppress(OSError):
            os.ftruncate(fd, 0)
            os.lseek(fd, 0, os.SEEK_SET)
            os.write(fd, f"{os.getpid()}\n".encode())
        self._fd = fd
        return self

    def _open(self) -> int:
        """A descriptor of the lock file (created, mode 0600, never through a link)."""
        try:
            return os.open(self.path, os.O_RDWR | os.O_CREAT | _NOFOLLOW, FILE_MODE)
        except OSError as error:
            raise SessionError(
                f"cannot create the lock file {self.path.name} ({error.strerror}); "
                "the session can only be opened where its folder is writable",
                path=self.path,
            ) from error

    def release(self, *, remove: bool = False) -> None:
        """Give the lock up (idempotent).

        The lock file stays unless `remove`: a writer that is done with the session for good
        (a headless experiment) removes it while it still holds the lock, so it never leaves
        empty `.lock` files behind; `acquire` notices a removed file and opens the new one,
        so a process that opened the old file just before cannot think it holds the lock.
        """
        if self._fd is None:
            return
        fd, self._fd = self._fd, None
        if remove and _names(self.path, fd):
            with contextlib.suppress(OSError):
                os.unlink(self.path)
        with contextlib.suppress(OSError):
            os.ftruncate(fd, 0)
        unlock(fd, self.path)
        os.close(fd)  # closing the last descriptor releases the flock

    def __enter__(self) -> SessionLock:
        return self.acquire()

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.release()


def _names(path: Path, fd: int) -> bool:
    """True while `path` is the file open as `fd` (same device and inode, not removed)."""
    try:
        there = os.stat(path, follow_symlinks=False)
    except OSError:
        return False
    held = os.fstat(fd)
    return (there.st_dev, there.st_ino) == (held.st_dev, held.st_ino)


def _read_pid(fd: int) -> int | None:
    """The pid the holder wrote into the lock file, if it is readable."""
    try:
        os.lseek(fd, 0, os.SEEK_SET)
        text = os.read(fd, 32).decode("ascii", "replace").strip()
    except OSError:
        return None
    return int(text) if text.isdigit() else None
