"""Bounded reads and guarded writes of the small files the program keeps (issue 12).

Session files, the theme settings file and the error log come from a folder anyone with the
user's rights can plant things in: a sparse 3 GB file, a FIFO, a link to /dev/zero or a
symlink where a temporary file will be written. One set of rules for all of them: regular
files only (checked on the open descriptor, opened non-blocking so a FIFO cannot hang), a
size limit checked with one `fstat` before a byte is read, and writes that never follow a
link. No pydantic here: the app's first frame reads the settings file through it.
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

MAX_SESSION_FILE_BYTES = 16 * 1024 * 1024
"""Largest session file read (16 MiB). A 20-round session of the 16x16 map is about 5 MB;
a larger file is listed as "too large" and refused, cheaply, before it is read."""

MAX_SETTINGS_FILE_BYTES = 64 * 1024
"""Largest theme settings file read (it holds one short JSON object)."""

_CHUNK = 1 << 20


class FileTooLarge(OSError):
    """A file is over its size limit; the message gives both sizes in plain words."""

    def __init__(self, path: Path | str, size: int, limit: int) -> None:
        super().__init__(
            errno.EFBIG, f"too large: {_size(size)}, the limit is {_size(limit)}", str(path)
        )
        self.size = size
        self.limit = limit


def _size(count: int) -> str:
    """A byte count for people ("3.2 GB", "16 MB", "812 bytes")."""
    for unit, scale in (("GB", 1 << 30), ("MB", 1 << 20), ("KB", 1 << 10)):
        if count >= scale:
            return f"{count / scale:.1f} {unit}".replace(".0 ", " ")
    return f"{count} bytes"


def check_regular(fd: int, path: Path | str) -> os.stat_result:
    """The `fstat` of an open descriptor; OSError unless it is a regular file."""
    info = os.fstat(fd)
    if stat.S_ISDIR(info.st_mode):
        raise IsADirectoryError(errno.EISDIR, os.strerror(errno.EISDIR), str(path))
    if not stat.S_ISREG(info.st_mode):
        raise OSError(errno.EINVAL, "not a regular file", str(path))
    return info


def read_limited(path: Path | str, limit: int, *, follow_links: bool = True) -> bytes:
    """The content of the regular file `path`, or `FileTooLarge` if it holds over `limit` bytes.

    The size is checked on the open descriptor before reading, and reading stops one byte past
    the limit (a file that grows while it is read is refused too).
    """
    flags = os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC | (0 if follow_links else os.O_NOFOLLOW)
    fd = os.open(path, flags)
    try:
        info = check_regular(fd, path)
        if info.st_size > limit:
            raise FileTooLarge(path, info.st_size, limit)
        first = os.read(fd, min(info.st_size, limit) + 1)  # usually the whole file at once
        if len(first) <= info.st_size:
            return first
        chunks: list[bytes] = [first]
        total = len(first)
        while chunk := os.read(fd, min(_CHUNK, limit + 1 - total)):
            chunks.append(chunk)
            total += len(chunk)
            if total > limit:
                raise FileTooLarge(path, total, limit)
        return b"".join(chunks)
    finally:
        os.close(fd)


def open_for_writing(path: Path | str, flags: int, mode: int = 0o600) -> int:
    """A descriptor to write the regular file `path`: never through a symlink (ELOOP), never
    blocking on a FIFO (ENXIO without a reader, EINVAL with one), mode 0600 when created."""
    fd = os.open(path, flags | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC, mode)
    try:
        check_regular(fd, path)
    except OSError:
        os.close(fd)
        raise
    return fd


def write_all(fd: int, data: bytes) -> None:
    """Write every byte of `data` to `fd`."""
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view) :]
