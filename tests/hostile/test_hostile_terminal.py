"""Issue 25, the process and its terminal: the real app in a real pty, which then goes away.

A terminal that disappears (sshd closing the pty of a dropped connection, `tmux kill-session`)
kept the app alive for ever on every screen but home: Textual's output thread died on the
first failed write, its full queue then blocked the event loop, SIGHUP's handler with it.
SIGTERM (systemd, docker stop) killed the app unsaved with the terminal left in the alternate
screen, mouse tracking on and the cursor hidden. Here the app runs as `python -m wumpus_tui`
in a pty of its own (`pty.fork`: the child leads a session whose controlling terminal is the
pty, as under sshd); closing the pty's master is the hangup. Every bound on time is generous
(the machine may be loaded): the figures are in `benchmarks/bench_hostile_terminal.py`.
"""

from __future__ import annotations

import os
import pty
import select
import signal
import sys
import time
from pathlib import Path

import pytest

from engine.session import SessionStore
from tests.tui.conftest import saved_session

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="a pty is POSIX only")

REPOSITORY = Path(__file__).resolve().parents[2]
GONE_WITHIN = 15.0
"""Seconds a test waits for the process to end (generous: only "gone", never speed)."""


class AppInPty:
    """`wumpus-tui` running in a pty of its own; `output` holds what it wrote so far."""

    def __init__(self, *args: str, env: dict[str, str] | None = None) -> None:
        environment = dict(os.environ)
        environment.update(
            PYTHONPATH=str(REPOSITORY), TERM="xterm-256color", COLUMNS="100", LINES="30"
        )
        environment.pop("WUMPUS_TUI_ASSUME_TERMINAL", None)
        environment.update(env or {})
        pid, fd = pty.fork()
        if pid == 0:  # the child: the app, nothing else
            try:
                os.execvpe(sys.executable, [sys.executable, "-m", "wumpus_tui", *args], environment)
            finally:
                os._exit(127)
        self.pid, self.fd = pid, fd
        self.output = b""
        self.exit_code: int | None = None
        self._resize(30, 100)

    def _resize(self, rows: int, columns: int) -> None:
        import fcntl
        import struct
        import termios

        fcntl.ioctl(self.fd, termios.TIOCSWINSZ, struct.pack("HHHH", rows, columns, 0, 0))

    def read(self, seconds: float) -> None:
        """Take in what the app writes for `seconds` (or until the pty ends)."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            ready, _, _ = select.select([self.fd], [], [], 0.05)
            if ready:
                try:
                    chunk = os.read(self.fd, 65536)
                except OSError:
                    return
                if not chunk:
                    return
                self.output += chunk

    def wait_for(self, text: str, timeout: float = 60.0) -> None:
        """Read until `text` appears on screen (fails after `timeout` seconds)."""
        needle = text.encode()
        start = len(self.output)
        end = time.monotonic() + timeout
        while needle not in self.output[start:]:
            assert time.monotonic() < end, f"{text!r} never appeared: {self.output[-800:]!r}"
            assert self.alive(), f"the app ended before {text!r}: {self.output[-800:]!r}"
            self.read(0.1)
        self.read(0.5)  # the rest of the frame, and the app settled on it

    def type(self, keys: str | bytes) -> None:
        """Type `keys` (bytes as a terminal sends them)."""
        os.write(self.fd, keys.encode() if isinstance(keys, str) else keys)
        self.read(0.3)

    def alive(self) -> bool:
        """Whether the process still runs (reaps it once it has ended)."""
        if self.exit_code is not None:
            return False
        pid, status = os.waitpid(self.pid, os.WNOHANG)
        if pid == 0:
            return True
        self.exit_code = os.waitstatus_to_exitcode(status)
        return False

    def close_terminal(self) -> None:
        """The terminal goes away: the pty's master is closed (the kernel hangs the pty up)."""
        os.close(self.fd)
        self.fd = -1

    def wait_gone(self, timeout: float = GONE_WITHIN) -> int:
        """Wait for the process to end, reading its last output; its exit code."""
        end = time.monotonic() + timeout
        while self.alive():
            if time.monotonic() > end:
                self.kill()
                pytest.fail(f"the app still ran {timeout:.0f} s after the terminal went away")
            if self.fd >= 0:
                self.read(0.05)
            else:
                time.sleep(0.05)
        if self.fd >= 0:
            self.read(0.2)
        assert self.exit_code is not None
        return self.exit_code

    def kill(self) -> None:
        """End the process whatever it does (a failed test leaves nothing behind)."""
        if self.alive():
            os.kill(self.pid, signal.SIGKILL)
            os.waitpid(self.pid, 0)
        if self.fd >= 0:
            os.close(self.fd)
            self.fd = -1


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    """An empty sessions folder."""
    path = tmp_path / "sessions"
    path.mkdir()
    return path


def at_interview(folder: Path) -> str:
    """A saved session whose round 0 is rated and finished: it opens on the interview."""
    from engine.stages import Stage

    session = saved_session(folder, rounds=1)
    stages = [*session.rounds[0].stages_done, Stage.REVIEW, Stage.RATE]
    session = session.with_round_changes(0, rating=5, choice="finish", stages_done=stages)
    SessionStore(folder).save(session)
    return session.id


def reach(folder: Path, screen: str) -> tuple[AppInPty, str | None, int]:
    """Start the app and bring it to `screen`; the session's id and its games so far."""
    if screen == "home":
        app = AppInPty("--sessions-dir", str(folder))
        app.wait_for("New session")
        return app, None, 0
    if screen == "game":
        session = saved_session(folder, demonstrations=3)
        app = AppInPty("--sessions-dir", str(folder), "--session", session.id)
        app.wait_for("Game 4 · 3 of 15 counted")
        app.type("\x1b[B")  # a move: a game under way (not kept, as the farewell says)
        return app, session.id, 3
    if screen == "training":
        session = saved_session(folder, demonstrations=15)
        app = AppInPty("--sessions-dir", str(folder), "--session", session.id)
        app.wait_for("the agent is learning")
        return app, session.id, 15
    if screen == "results":
        session = saved_session(folder, rounds=1)
        app = AppInPty("--sessions-dir", str(folder), "--session", session.id)
        app.wait_for("Round 0 · the agent")
        return app, session.id, 15
    assert screen == "interview"
    session_id = at_interview(folder)
    app = AppInPty("--sessions-dir", str(folder), "--session", session_id)
    app.wait_for("closing questions")
    return app, session_id, 15


def assert_saved_and_free(folder: Path, session_id: str | None, games: int):  # type: ignore[no-untyped-def]
    """The session on disk holds its games, and its lock is free (another process opens it)."""
    if session_id is None:
        return None
    store = SessionStore(folder)
    opened = store.open(session_id)  # raises if the lock were still held
    try:
        assert len(opened.session.demonstrations) == games
        return opened.session
    finally:
        opened.close()


@pytest.mark.parametrize("screen", ["home", "game", "training", "results", "interview"])
def test_a_vanished_terminal_saves_and_ends_the_app(folder: Path, screen: str) -> None:
    app, session_id, games = reach(folder, screen)
    try:
        app.close_terminal()
        code = app.wait_gone()
    finally:
        app.kill()
    assert code == 129, code  # 128 + SIGHUP: a dropped connection is not a clean exit
    assert_saved_and_free(folder, session_id, games)


def test_typed_answers_are_saved_when_the_terminal_vanishes(folder: Path) -> None:
    app, session_id, games = reach(folder, "interview")
    try:
        app.type("It learned to avoid the holes")
        app.close_terminal()
        assert app.wait_gone() == 129
    finally:
        app.kill()
    session = assert_saved_and_free(folder, session_id, games)
    assert session.interview is not None
    assert "It learned to avoid the holes" in session.interview.answers.values()


RESTORED = {
    "the alternate screen left": b"\x1b[?1049l",
    "the cursor shown": b"\x1b[?25h",
    "mouse tracking off": b"\x1b[?1000l",
    "any-event mouse tracking off": b"\x1b[?1003l",
    "bracketed paste off": b"\x1b[?2004l",
}


@pytest.mark.parametrize("screen", ["game", "interview"])
def test_sigterm_saves_restores_the_terminal_and_exits_143(folder: Path, screen: str) -> None:
    app, session_id, games = reach(folder, screen)
    try:
        if screen == "interview":
            app.type("yes, mostly")
        before = len(app.output)
        os.kill(app.pid, signal.SIGTERM)
        code = app.wait_gone()
    finally:
        app.kill()
    assert code == 143, code  # 128 + SIGTERM, as a service manager expects
    written = app.output[before:]
    for what, sequence in RESTORED.items():
        assert sequence in written, f"{what}: {written[-400:]!r}"
    # Nothing switches the terminal back after it was restored.
    assert written.rfind(b"\x1b[?1049h") < written.rfind(b"\x1b[?1049l")
    session = assert_saved_and_free(folder, session_id, games)
    if screen == "interview":
        assert session.interview is not None
        assert "yes, mostly" in session.interview.answers.values()


def test_a_dumb_terminal_gets_one_plain_line_and_nothing_starts(folder: Path) -> None:
    app = AppInPty("--sessions-dir", str(folder), env={"TERM": "dumb"})
    try:
        code = app.wait_gone()
    finally:
        app.kill()
    assert code == 2
    text = app.output.decode()
    assert "\x1b" not in text  # not one escape sequence
    assert "cannot show full-screen programs (TERM=dumb)" in text
    assert "WUMPUS_TUI_ASSUME_TERMINAL=1" in text
    assert list(folder.iterdir()) == []  # nothing created


def test_a_dumb_terminal_said_to_be_able_starts_the_app(folder: Path) -> None:
    app = AppInPty(
        "--sessions-dir", str(folder), env={"TERM": "dumb", "WUMPUS_TUI_ASSUME_TERMINAL": "1"}
    )
    try:
        app.wait_for("New session")
        app.type("q")
        assert app.wait_gone() == 0
    finally:
        app.kill()


def test_the_terminal_check_reads_only_term_and_its_overrides() -> None:
    from wumpus_tui.terminal_check import terminal_refusal

    assert terminal_refusal({"TERM": "xterm-256color"}) is None
    assert terminal_refusal({}) is None  # no TERM at all: Textual's escapes are still right
    assert terminal_refusal({"TERM": "DUMB"}) is not None
    assert terminal_refusal({"TERM": "dumb", "WUMPUS_TUI_ASSUME_TERMINAL": "1"}) is None
    # A browser tab (textual-serve sets the driver): the page draws, whatever TERM says.
    assert terminal_refusal({"TERM": "dumb", "TEXTUAL_DRIVER": "textual_serve:Driver"}) is None


class FlakyTerminal:
    """A terminal file whose writes fail as `errors` says, in turn (None: succeeds)."""

    def __init__(self, *errors: OSError | None) -> None:
        self.errors = list(errors)
        self.written: list[str] = []

    def write(self, text: str) -> int:
        error = self.errors.pop(0) if self.errors else None
        if error is not None:
            raise error
        self.written.append(text)
        return len(text)

    def flush(self) -> None:
        error = self.errors.pop(0) if self.errors else None
        if error is not None:
            raise error

    def fileno(self) -> int:
        return 2


def test_a_dead_terminal_never_stops_the_output_thread() -> None:
    import errno

    from wumpus_tui.terminal_driver import GuardedOutput

    dead = GuardedOutput(FlakyTerminal(OSError(errno.EIO, "Input/output error")))  # type: ignore[arg-type]
    assert dead.write("\x1b[?1049l") == len("\x1b[?1049l")  # swallowed, not raised
    dead.flush()
    assert dead.failed
    dead.write("more")  # dropped from now on
    assert dead._file.written == []  # type: ignore[attr-defined]


def test_a_full_non_blocking_terminal_is_waited_for_not_given_up() -> None:
    from wumpus_tui.terminal_driver import GuardedOutput

    busy = FlakyTerminal(None, BlockingIOError(), BlockingIOError(), None)
    output = GuardedOutput(busy)  # type: ignore[arg-type]
    output.write("frame")
    output.flush()  # EAGAIN twice, then it drains
    assert not output.failed
    assert busy.written == ["frame"]


def test_the_app_draws_through_the_terminal_driver_on_posix() -> None:
    from textual.drivers.linux_driver import LinuxDriver

    from tests.tui.conftest import build_app
    from wumpus_tui.terminal_driver import TerminalDriver

    driver_class = build_app(None).get_driver_class()  # type: ignore[arg-type]
    assert issubclass(driver_class, LinuxDriver)
    assert driver_class is TerminalDriver
