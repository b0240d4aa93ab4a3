"""The operating system's exclusive lock on an open lock file, wherever the program runs.

`fcntl.flock` on POSIX and `msvcrt.locking` on Windows are both released by the OS when the
holding process dies, which is why the session lock is built on them. Where neither module
exists, a marker file `<name>.held` holding the owner's pid stands in: it is taken with an
exclusive create, and a marker whose pid no longer runs is stale and taken over, so a killed
holder does not lock a session for ever.
"""

from __future__ import annotations

import contextlib
import errno
import os
from pathlib import Path

try:  # POSIX
    import fcntl
except ImportError:  # Windows, or a platform without it
    fcntl = None  # type: ignore[assignment]

try:  # Windows
    import msvcrt
except ImportError:
    msvcrt = None  # type: ignore[assignment]

# msvcrt locks byte ranges, and a locked range cannot be read by others on Windows: lock one
# byte far past the pid the holder writes at offset 0, so a refused process can still read it.
_WINDOWS_LOCK_OFFSET = 1 << 20


def lock_kind() -> str:
    """Which mechanism this process uses: "flock", "msvcrt" or "marker"."""
    if fcntl is not None:
        return "flock"
    if msvcrt is not None:
        return "msvcrt"
    return "marker"


def lock_exclusive(fd: int, path: Path) -> None:
    """Take an exclusive lock on the open file `fd` (at `path`) without waiting.

    Raises `OSError` when someone else holds it.
    """
    kind = lock_kind()
    if kind == "flock":
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    elif kind == "msvcrt":
        os.lseek(fd, _WINDOWS_LOCK_OFFSET, os.SEEK_SET)
        msvcrt.locking(fd, msvcrt.LK_NBLCK, 1)
    else:
        _take_marker(_marker_path(path))


def unlock(fd: int, path: Path) -> None:
    """Release the lock taken by `lock_exclusive` (closing `fd` also does, but for the marker)."""
    kind = lock_kind()
    with contextlib.suppress(OSError):
        if kind == "flock":
            fcntl.flock(fd, fcntl.LOCK_UN)
        elif kind == "msvcrt":
            os.lseek(fd, _WINDOWS_LOCK_OFFSET, os.SEEK_SET)
            msvcrt.locking(fd, msvcrt.LK_UNLCK, 1)
        else:
            marker = _marker_path(path)
            if _marker_pid(marker) == os.getpid():
                marker.unlink()


def _marker_path(path: Path) -> Path:
    return path.with_name(f"{path.name}.held")


def _take_marker(marker: Path) -> None:
    """Create the marker exclusively; take over a stale one (its pid is gone) once."""
    for _attempt in range(2):
        try:
            fd = os.open(marker, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        except FileExistsError:
            pid = _marker_pid(marker)
            if pid is not None and _pid_alive(pid):
                raise OSError(errno.EAGAIN, f"held by pid {pid}", str(marker)) from None
            with contextlib.suppress(FileNotFoundError):
                marker.unlink()
            continue
        try:
            os.write(fd, f"{os.getpid()}\n".encode())
        finally:
            os.close(fd)
        return
    raise OSError(errno.EAGAIN, "another process took the lock first", str(marker))


def _marker_pid(marker: Path) -> int | None:
    try:
        text = marker.read_text(encoding="ascii", errors="replace").strip()
    except OSError:
        return None
    return int(text) if text.isdigit() else None


def _pid_alive(pid: int) -> bool:
    """True when a process with this pid runs (signal 0 checks without sending anything)."""
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # e.g. PermissionError: it exists, owned by someone else
        return True
    return True
