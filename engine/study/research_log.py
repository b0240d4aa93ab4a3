"""The researcher's log: `study.log` in the study folder, one line per problem at the door.

A participant is told plain words ("please tell the researcher"); what went wrong (which
file, which field) goes here for the researcher. Lines are made safe (no escapes), never
hold a code or a key, and a log that cannot be written never stops the participant.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path

from engine.demonstrations import now_iso
from engine.file_limits import open_for_writing, write_all
from engine.text_safety import safe_line

LOG_NAME = "study.log"
"""The log file in the study folder."""


def log_problem(folder: Path, text: str) -> None:
    """Append one line `<time> <text>` to the study's log (silently skipped on failure)."""
    line = f"{now_iso()} {safe_line(text)}\n".encode("utf-8", errors="replace")
    with contextlib.suppress(OSError):
        fd = open_for_writing(folder / LOG_NAME, os.O_WRONLY | os.O_CREAT | os.O_APPEND)
        try:
            write_all(fd, line)
        finally:
            os.close(fd)
