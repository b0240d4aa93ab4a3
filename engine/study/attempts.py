"""The wrong-code limit (DESIGN §15), shared by every door and process of a study.

Failures are kept as times in `attempts.json` in the study folder, read and written under the
study's lock, so a second terminal, an SSH login or a browser tab gets no fresh count. Rule:
after `FREE_FAILURES` failures within `WINDOW_SECONDS`, each further try must wait after the
last failure, 1 s after the fifth, doubling with every further failure, at most 60 s. A try
made during the wait is refused without being checked (and is not counted).
"""

from __future__ import annotations

import json
from pathlib import Path

from engine.file_limits import read_limited

ATTEMPTS_NAME = "attempts.json"
"""The file of recent wrong-code times in the study folder."""

FREE_FAILURES = 5
"""Failures allowed within the window before tries must wait."""
WINDOW_SECONDS = 600.0
"""How long a failure counts (10 minutes)."""
FIRST_WAIT = 1.0
"""The wait after the fifth failure; it doubles with each further one."""
MAX_WAIT = 60.0
"""The longest wait."""

MAX_KEPT = 200
"""Most failure times kept (the wait is at its maximum long before)."""


def recent_failures(times: list[float], now: float) -> list[float]:
    """The failure times that still count at `now` (within the window), oldest first.

    A time after `now` (another process's clock, or this one set back) counts as `now`:
    a clock change must never clear the count, nor make a wait last longer than the rule's.
    """
    return sorted(min(t, now) for t in times if now - WINDOW_SECONDS < t)[-MAX_KEPT:]


def required_wait(times: list[float], now: float) -> float:
    """Seconds a try at `now` must still wait (0: it may be checked), from the failures."""
    recent = recent_failures(times, now)
    if len(recent) < FREE_FAILURES:
        return 0.0
    wait = min(MAX_WAIT, FIRST_WAIT * 2.0 ** (len(recent) - FREE_FAILURES))
    return max(0.0, recent[-1] + wait - now)


def read_failures(path: Path, now: float) -> tuple[list[float], bool]:
    """The failure times in `path` (none if it does not exist), and whether it was damaged.

    A file that cannot be read as a list of times is taken as the limit reached just now
    (`FREE_FAILURES` failures at `now`): a damaged count must never be a fresh start. The
    caller writes that state back, so the damage costs one wait, not a wait at every try.
    """
    try:
        data = json.loads(read_limited(path, 1 << 20).decode("utf-8"))
        times = [float(t) for t in data["failures"]]
    except FileNotFoundError:
        return [], False
    except (OSError, ValueError, TypeError, KeyError):
        return [now] * FREE_FAILURES, True
    return recent_failures(times, now), False


def failures_bytes(times: list[float]) -> bytes:
    """The file's bytes for these failure times."""
    return (json.dumps({"failures": times}) + "\n").encode("utf-8")


def wait_words(seconds: float) -> str:
    """'Please wait 8 seconds before you try again.' (whole seconds, rounded up)."""
    whole = max(1, int(-(-seconds // 1)))
    return f"Please wait {whole} second{'s' if whole != 1 else ''} before you try again."
