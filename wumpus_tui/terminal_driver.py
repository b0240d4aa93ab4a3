"""`TerminalDriver`: Textual's Linux driver, made to notice a terminal that has gone away.

Why: when the terminal disappears (an SSH connection drops and sshd closes the pty, a tmux
session is killed), Textual 8's `LinuxDriver` keeps the process alive for ever. Its output
thread dies on the first write that fails (EIO), so the bounded output queue fills and the
next write blocks the event loop, SIGHUP's handler included; its input thread reads "end of
file" in a loop, burning a core; and the kernel's SIGCONT after the hangup restarts
application mode on the dead terminal. This driver keeps Textual's code and only:

- gives the output thread a file whose failed writes are dropped (and remembered), so no
  write ever blocks or kills the thread, and drops writes outright once the terminal is gone;
- watches the terminal for a hangup (`poll` reports POLLHUP on a pty whose other end closed,
  without taking any input from it) and then stops the input thread and tells the App with
  `TerminalDriver.Closed`, so the session is saved and the app exits even if no SIGHUP comes
  (a process started with SIGHUP ignored, or not in the terminal's foreground group);
- ignores SIGCONT's restart once the terminal is gone.
"""

from __future__ import annotations

import contextlib
import select
import sys
import threading
import time
from typing import IO, Any

from textual.drivers.linux_driver import LinuxDriver
from textual.message import Message

HANGUP_POLL_SECONDS = 0.2
"""How often the watcher looks for a hangup (the app is told within this time)."""

DRAIN_SECONDS = 5.0
"""How long a terminal that takes no output (non-blocking, full) is waited for."""

_GONE = select.POLLHUP | select.POLLERR | select.POLLNVAL


def terminal_hung_up(fd: int, wait: float = 0.0) -> bool:
    """Whether the terminal on `fd` has hung up (its other end closed), waiting up to `wait`
    seconds for it; nothing is read from it."""
    poller = select.poll()
    try:
        poller.register(fd, 0)  # no events asked for: only hangup and errors are reported
        return any(mask & _GONE for _, mask in poller.poll(int(wait * 1000)))
    except (OSError, ValueError):
        return True


class GuardedOutput:
    """The terminal's output file for Textual's writer thread: a failed write is dropped.

    Why: an exception in the writer thread ends it, and every later write then blocks on its
    full queue (the event loop with it). Once a write has failed, nothing more is written.
    """

    def __init__(self, file: IO[str]) -> None:
        self._file = file
        self.failed = False
        """A write or flush failed: the terminal is gone (or unusable) and is left alone."""

    def write(self, text: str) -> int:
        """Write `text` unless the terminal has failed before; never raises."""
        if self.failed:
            return len(text)
        try:
            return self._file.write(text)
        except BlockingIOError:  # a terminal left non-blocking (some SSH set-ups): it drains
            self._drain()
            return len(text)
        except (OSError, ValueError):
            self.failed = True
            return len(text)

    def flush(self) -> None:
        """Flush unless the terminal has failed before; never raises."""
        if self.failed:
            return
        try:
            self._file.flush()
        except BlockingIOError:
            self._drain()
        except (OSError, ValueError):
            self.failed = True

    def _drain(self) -> None:
        """Wait for a full, non-blocking terminal to take the rest; one that never does (in
        `DRAIN_SECONDS`) or fails is given up (a frame may be drawn badly, never twice)."""
        deadline = time.monotonic() + DRAIN_SECONDS
        while time.monotonic() < deadline:
            time.sleep(0.01)
            try:
                self._file.flush()
                return
            except BlockingIOError:
                continue
            except (OSError, ValueError):
                break
        self.failed = True

    def fileno(self) -> int:
        """The terminal's file descriptor."""
        return self._file.fileno()

    def isatty(self) -> bool:
        """Whether the file is a terminal (as the file says)."""
        with contextlib.suppress(OSError, ValueError):
            return self._file.isatty()
        return False


class TerminalDriver(LinuxDriver):
    """Textual's Linux driver that saves and exits the app when its terminal goes away."""

    class Closed(Message):
        """The terminal hung up: the App saves and exits as after SIGHUP."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._output = GuardedOutput(sys.__stderr__)  # Textual writes to stderr's terminal
        self._file = self._output
        self._gone = threading.Event()
        self._watching = threading.Event()
        self._watcher: threading.Thread | None = None

    @property
    def terminal_gone(self) -> bool:
        """The terminal has hung up or a write to it failed."""
        return self._gone.is_set() or self._output.failed

    def write(self, data: str) -> None:
        """Queue `data` for the terminal; dropped once the terminal is gone (never blocks)."""
        if self.terminal_gone or self._writer_thread is None:
            return
        super().write(data)

    def start_application_mode(self) -> None:
        """Textual's start, then the hangup watcher (not again on a terminal already gone)."""
        if self.terminal_gone or terminal_hung_up(self.fileno):
            self._gone.set()
            self.send_message(TerminalDriver.Closed())  # nobody to draw for: the App leaves
            return
        super().start_application_mode()
        self._watching.set()  # a watcher still running since a suspend carries on
        if self._watcher is None or not self._watcher.is_alive():
            self._watcher = threading.Thread(
                target=self._watch, name="wumpus-hangup-watch", daemon=True
            )
            self._watcher.start()

    def stop_application_mode(self) -> None:
        """Textual's restore of the terminal (its writes are dropped if the terminal is gone)."""
        self._watching.clear()
        super().stop_application_mode()

    def close(self) -> None:
        """Stop the output thread; a writer that cannot take the last item is not waited for."""
        self._watching.clear()
        writer = self._writer_thread
        if writer is None or not writer.is_alive():
            return
        super().close()

    def _sigcont_application(self, *args: Any) -> None:
        """SIGCONT (also sent by the kernel right after a hangup): resume only on a live tty."""
        if self.terminal_gone or terminal_hung_up(self.fileno):
            self._gone.set()
            return
        super()._sigcont_application(*args)

    def _watch(self) -> None:
        """The watcher thread: on a hangup stop the input thread and tell the App, once."""
        while self._watching.is_set():
            if self._output.failed or terminal_hung_up(self.fileno, HANGUP_POLL_SECONDS):
                self._gone.set()
                self.exit_event.set()  # the input thread would read "end of file" for ever
                self.send_message(TerminalDriver.Closed())
                return
