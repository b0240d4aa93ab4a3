"""The error log: tracebacks go here, with API keys taken out, never onto the screen.

Why a file of its own: a demonstrator cannot use a traceback, whoever helps them can, and
both the round worker and the hangup path write it.
"""

from __future__ import annotations

import os
from pathlib import Path

LOG_FOLDER, LOG_NAME = ".logs", "wumpus-tui.log"
"""The error log: `<sessions folder>/.logs/wumpus-tui.log` (folder 0700, file 0600)."""


def redact_text(text: str) -> str:
    """`text` without the values of secret-looking environment variables (API keys)."""
    from engine.session.redaction import redact_plain, redact_secrets

    text = redact_secrets(text.encode("utf-8", "replace")).decode("utf-8", "replace")
    return redact_plain(text)


def write_log(folder: Path, text: str) -> Path:
    """Append `text` (secrets redacted) to the error log under `folder`; the log's path.

    The folder is made 0700 and the file 0600 (a traceback can hold paths and data), and a
    symlink in their place is refused rather than followed.
    """
    logs = Path(folder) / LOG_FOLDER
    if logs.is_symlink():
        raise OSError(f"{logs} is a symbolic link")
    logs.mkdir(mode=0o700, parents=True, exist_ok=True)
    os.chmod(logs, 0o700)
    path = logs / LOG_NAME
    from engine.file_limits import open_for_writing

    # Issue 12: a FIFO as the log froze the app; a regular file only, opened non-blocking.
    fd = open_for_writing(path, os.O_WRONLY | os.O_CREAT | os.O_APPEND)
    try:
        os.fchmod(fd, 0o600)
        data = memoryview(redact_text(text.rstrip("\n") + "\n\n").encode("utf-8", "replace"))
        while data:
            data = data[os.write(fd, data) :]
    finally:
        os.close(fd)
    return path


def log_failure(folder: Path, text: str) -> str:
    """Write `text` to the error log; one sentence saying where it is (or why it is not)."""
    try:
        path = write_log(folder, text)
    except OSError as error:
        return f"The technical details could not be written to a log ({error.strerror or error})."
    home = Path.home()
    shown = f"~/{path.relative_to(home)}" if path.is_relative_to(home) else str(path)
    return f"The technical details are in {shown}."
