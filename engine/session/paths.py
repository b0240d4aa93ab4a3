"""Paths the session layer is given from outside: symlinks followed once, folder names that no
system would accept refused in one plain line (issue 12)."""

from __future__ import annotations

import os
from pathlib import Path

from engine.session.errors import SessionError, printable


def real_file(path: Path) -> Path:
    """`path` with symbolic links followed, when it is one (else `path` as given).

    Why (issue 12): saving through a symlinked `--session PATH` replaced the link with a
    file; the file behind the link is the one to lock, read and write.
    """
    if path.is_symlink():
        return Path(os.path.realpath(path))
    return path


NAME_MAX, PATH_MAX = 255, 4095
"""Longest file name and path (bytes) POSIX systems accept; longer ones fail on every call."""


def check_folder_name(folder: Path) -> None:
    """`SessionError` in one plain line if no file could ever be made in `folder`.

    Why (issue 12): a 5000-character sessions folder raised a raw OSError from the first
    `is_dir()` and crashed the home screen.
    """
    text = os.fsencode(folder)
    problem = None
    if b"\0" in text:
        problem = "holds a NUL character"
    elif len(text) > PATH_MAX:
        problem = f"is {len(text)} bytes long (the system allows {PATH_MAX})"
    elif any(len(part) > NAME_MAX for part in text.split(b"/")):
        problem = f"has a part longer than {NAME_MAX} bytes"
    if problem is not None:
        shown = printable(str(folder))
        shown = shown if len(shown) <= 60 else shown[:57] + "..."
        raise SessionError(f"the sessions folder {shown} {problem}: choose another folder")
