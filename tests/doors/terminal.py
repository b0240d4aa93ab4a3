"""What a participant sees, rebuilt from the bytes a door sends (pyte, a VT emulator).

Why an emulator: the app draws with cursor moves and colours, so its words are never one run
of bytes; a test that waits for words must read the screen they make. The SSH test feeds it
from a pty (pexpect), the browser test from the page's websocket frames.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import pyte

ARROWS = {"up": "\x1b[A", "down": "\x1b[B", "right": "\x1b[C", "left": "\x1b[D"}
ENTER = "\r"


class Screen:
    """A pyte screen of `columns` x `lines` fed with bytes; `text` is what it shows."""

    def __init__(self, columns: int = 80, lines: int = 24) -> None:
        self.screen = pyte.Screen(columns, lines)
        self.stream = pyte.ByteStream(self.screen)

    def feed(self, data: bytes) -> None:
        """Bytes the door sent."""
        self.stream.feed(data)

    def resize(self, columns: int, lines: int) -> None:
        """The terminal changed size (the app redraws)."""
        self.screen.resize(lines, columns)

    @property
    def text(self) -> str:
        """The screen's lines, joined by newlines."""
        return "\n".join(line.rstrip() for line in self.screen.display)

    def flat(self) -> str:
        """The screen's words with runs of spaces and line ends made one space (a sentence
        the app wraps across lines still matches)."""
        return " ".join(self.text.split())


def wait_until(
    pump: Callable[[], None],
    ready: Callable[[], bool],
    timeout: float,
    describe: Callable[[], str],
) -> None:
    """Call `pump` (read what arrived) until `ready()`; fail with `describe()` after `timeout`."""
    deadline = time.monotonic() + timeout
    while True:
        pump()
        if ready():
            return
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout} s; the screen:\n{describe()}")
        time.sleep(0.02)


def has_words(screen: Screen, *words: str) -> bool:
    """True when every one of `words` is on the screen (case-insensitive, spaces folded)."""
    flat = screen.flat().lower()
    return all(" ".join(word.lower().split()) in flat for word in words)
