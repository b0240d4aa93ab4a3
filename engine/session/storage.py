"""The storage seam: every file operation sessions need, and the atomic save built on it.

All disk access of the session layer goes through one `Storage` object, so tests can inject
ENOSPC or EACCES (they run as root, where chmod does not make files unwritable) by
overriding a method, and the atomic-save logic is tested against real failures.
"""

from __future__ import annotations

import contextlib
import errno
import os
from pathlib import Path

from engine.file_limits import MAX_SESSION_FILE_BYTES, read_limited
from engine.session.errors import SessionSaveError

FILE_MODE = 0o600
"""Session, temporary and lock files are readable and writable by their owner only."""


class Storage:
    """Plain POSIX file operations; subclass and override one method to inject a failure."""

    def read_bytes(self, path: Path) -> bytes:
        """The whole content of the regular file `path` (OSError for a folder, FIFO, device;
        `FileTooLarge` over `MAX_SESSION_FILE_BYTES`).

        Opened non-blocking and checked before reading (issue 7): a FIFO named `x.json` in the
        sessions folder would otherwise hang a listing forever, and a device never ends. The
        size is checked before a byte is read (issue 12: a sparse 3 GB file took 2.3 GB).
        """
        return read_limited(path, MAX_SESSION_FILE_BYTES)

    def write_new(self, path: Path, data: bytes) -> None:
        """Create or truncate `path` (mode 0600), write all of `data`, flush and fsync it.

        A symlink at `path` is refused (ELOOP), not followed: the temporary file of a save
        must never write through a link planted in the sessions folder; a FIFO planted there
        is refused too instead of blocking the save (`engine.file_limits.open_for_writing`).
        """
        from engine.file_limits import open_for_writing, write_all

        fd = open_for_writing(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, FILE_MODE)
        try:
            write_all(fd, data)
            self.fsync_file(fd, path)
        finally:
            os.close(fd)

    def fsync_file(self, fd: int, path: Path) -> None:
        """Flush the open file `fd` (at `path`) to disk before it is renamed into place.

        A method of the seam, so tests observe it: a save that skipped it would survive every
        test that only reads the file back (issue 13).
        """
        os.fsync(fd)

    def chmod(self, path: Path, mode: int) -> None:
        """Set the permission bits of `path`."""
        os.chmod(path, mode)

    def replace(self, source: Path, target: Path) -> None:
        """Rename `source` over `target` atomically (same folder)."""
        os.replace(source, target)

    def fsync_dir(self, folder: Path) -> None:
        """Flush the folder entry so a rename survives a power cut."""
        fd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)

    def remove(self, path: Path) -> None:
        """Delete `path` (FileNotFoundError if it is not there)."""
        os.unlink(path)

    def list_names(self, folder: Path) -> list[str]:
        """Names of the entries of `folder` (empty if the folder does not exist)."""
        try:
            return os.listdir(folder)
        except FileNotFoundError:
            return []

    def make_dirs(self, folder: Path) -> None:
        """Create `folder` and its parents (mode 0700) if they are missing."""
        folder.mkdir(mode=0o700, parents=True, exist_ok=True)

    def signature(self, path: Path) -> tuple[int, int, int]:
        """(modification time in ns, size, inode): what changes when a file is saved again,
        even on a filesystem whose clock ticks in seconds (an atomic save makes a new inode).
        One stat gives the listing both its order and its cache key."""
        info = path.stat()
        return info.st_mtime_ns, info.st_size, info.st_ino


def temporary_path(target: Path) -> Path:
    """The hidden temporary file next to `target`: `.<id>.json.tmp` (never matched by *.json)."""
    return target.with_name(f".{target.name}.tmp")


def _reason(error: OSError, target: Path) -> str:
    """What went wrong, in plain words."""
    code = error.errno
    if code in (errno.ENOSPC, getattr(errno, "EDQUOT", errno.ENOSPC)):
        return f"The disk is full: could not save {target.name}"
    if code in (errno.EACCES, errno.EPERM):
        return f"Permission denied: could not write in the folder {target.parent}"
    if code == errno.EROFS:
        return f"The disk is read-only: could not save {target.name}"
    return f"Could not save {target.name} ({error.strerror or error})"


def atomic_write(storage: Storage, target: Path, data: bytes) -> None:
    """Write `data` to `target` so that a crash leaves either the old file or the new one.

    Writes the hidden temporary file in the same folder, fsyncs it, sets mode 0600, renames it
    over `target` and fsyncs the folder. On failure the temporary file is removed, `target` is
    as it was, and `SessionSaveError` says what happened and where the earlier work is.
    """
    tmp = temporary_path(target)
    existed = target.exists()
    try:
        storage.write_new(tmp, data)
        storage.chmod(tmp, FILE_MODE)
        storage.replace(tmp, target)
    except OSError as error:
        with contextlib.suppress(OSError):
            storage.remove(tmp)
        kept = (
            f"Your earlier work is still in {target}."
            if existed
            else "Nothing of this session had been saved yet."
        )
        raise SessionSaveError(
            "saving failed", path=target, message=f"{_reason(error, target)}. {kept}"
        ) from error
    try:
        storage.fsync_dir(target.parent)
    except OSError as error:
        raise SessionSaveError(
            "saving may not be durable",
            path=target,
            message=(
                f"{_reason(error, target)}: the new file is in place but the folder could not be "
                f"flushed to disk; save again to be sure. The file is {target}."
            ),
        ) from error
