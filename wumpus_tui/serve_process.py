"""The processes behind `study serve`'s tabs: one `study join` per tab, and one kept warm.

Why a module apart from the server: how a door's process starts and ends (exec, its own
process group, SIGHUP if the server dies, a bounded stop) is the part that must never leave
a process behind, and it is tested through the server's tabs. Why a warm spare: starting
`study join` imports the engine and Textual (seconds on a busy machine); a participant who
opens the page should see the code screen at once, so one process is started ahead, its
frames discarded until a tab takes it, then resized to the tab (a full redraw).
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import os
import signal
import sys
from collections.abc import Awaitable, Callable
from pathlib import Path

from textual_serve.app_service import AppService
from textual_serve.download_manager import DownloadManager

log = logging.getLogger("wumpus_tui.study_serve")

QUIT_GRACE = 3.0
"""Seconds the app has to leave after the quit, then again after SIGHUP, before SIGKILL."""
SPARE_SIZE = (80, 24)
"""The size a warm spare starts at (a tab resizes it when it takes it)."""
MAX_PRELUDE = 256 * 1024
"""Bytes of a spare's first output kept (the modes and its first screen fit many times)."""
SPARE_READY_TIMEOUT = 120.0
"""Seconds a spare's first frame is waited for, to log that it is ready."""


def join_argv(folder: Path) -> list[str]:
    """The participant's door, `wumpus-tui study join DIR`, as an argv (no shell): `-P` keeps
    the working folder off `sys.path`."""
    return [sys.executable, "-P", "-m", "wumpus_tui", "study", "join", str(folder)]


def _hang_up_with_parent() -> None:
    """In the child, before exec: SIGHUP when the server dies (Linux), like a dropped line."""
    with contextlib.suppress(Exception):
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGHUP)  # PR_SET_PDEATHSIG


class StudyAppService(AppService):
    """One tab's `study join` process: started by exec, stopped within bounded time."""

    def __init__(self, argv: list[str], **kwargs: object) -> None:
        super().__init__(" ".join(argv), **kwargs)  # type: ignore[arg-type]
        self.argv = argv
        self.drawn = False
        """The app has sent its first frame (before that, a quit would not be read)."""
        self.first_frame = asyncio.Event()
        """Set with `drawn`, for whoever waits for the app to be up."""
        self.prelude: bytearray | None = None
        """A spare's first output, kept for the tab that takes it: the terminal modes the app
        sets once at its start (cursor hidden, bracketed paste, mouse, focus) come only there."""

    async def _open_app_process(
        self, width: int = 80, height: int = 24
    ) -> asyncio.subprocess.Process:
        """Start the app without a shell, in a process group of its own."""
        environment = self._build_environment(width=width, height=height)
        preexec = _hang_up_with_parent if sys.platform.startswith("linux") else None
        self._process = process = await asyncio.create_subprocess_exec(
            *self.argv,
            stdin=asyncio.subprocess.PIPE,
            stdout=asyncio.subprocess.PIPE,
            stderr=asyncio.subprocess.PIPE,
            env=environment,
            start_new_session=True,
            preexec_fn=preexec,
        )
        assert process.stdin is not None
        self._stdin = process.stdin
        return process

    @property
    def pid(self) -> int | None:
        """The app's process id (None before it starts)."""
        return None if self._process is None else self._process.pid

    async def on_data(self, payload: bytes) -> None:
        """A frame for the page (the app is up)."""
        self.drawn = True
        self.first_frame.set()
        if self.prelude is not None:
            if len(self.prelude) < MAX_PRELUDE:
                self.prelude += payload
            return
        await super().on_data(payload)

    async def stop(self) -> None:
        """Ask the app to quit; SIGHUP after `QUIT_GRACE` (at once if it has not drawn yet: a
        tab closed as it opened), SIGKILL after another; wait for it."""
        task, self._task = self._task, None
        process = self._process
        if task is None or process is None:
            return
        if self.drawn:
            with contextlib.suppress(Exception):
                await asyncio.wait_for(self.send_meta({"type": "quit"}), QUIT_GRACE)
        else:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(process.pid, signal.SIGHUP)
        for sig in (signal.SIGHUP, signal.SIGKILL):
            try:
                await asyncio.wait_for(process.wait(), QUIT_GRACE)
                break
            except TimeoutError:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(process.pid, sig)
        await process.wait()
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(process.pid, signal.SIGKILL)  # anything the app left in its group
        task.cancel()
        with contextlib.suppress(asyncio.CancelledError, Exception):
            await task

    @property
    def alive(self) -> bool:
        """The process runs and its reader has not ended."""
        process = self._process
        return (
            process is not None
            and process.returncode is None
            and self._task is not None
            and not self._task.done()
        )

    async def attach(
        self,
        write_bytes: Callable[[bytes], Awaitable[None]],
        write_str: Callable[[str], Awaitable[None]],
        close: Callable[[], Awaitable[None]],
        width: int,
        height: int,
    ) -> None:
        """Hand a warm spare to a tab: its frames go to the tab from now on, and a resize to
        the tab's size makes the app draw the whole screen again."""
        self.remote_write_bytes = write_bytes
        self.remote_write_str = write_str
        self.remote_close = close
        prelude, self.prelude = self.prelude, None
        if prelude:
            await write_bytes(bytes(prelude))
        if (width, height) == SPARE_SIZE:  # the same size would redraw only what changed
            await self.set_terminal_size(width - 1, height)
        await self.set_terminal_size(width, height)


async def _discard(data: object = None) -> None:
    """Where a spare's frames go until a tab takes it."""


class Spare:
    """At most one warm `study join` waiting for a tab; refilled after each take."""

    def __init__(self, argv: list[str], download_manager: DownloadManager) -> None:
        self.argv = argv
        self.download_manager = download_manager
        self.service: StudyAppService | None = None
        self._refill: asyncio.Task[None] | None = None
        self._reaped: asyncio.Future[None] | None = None
        self._ready: asyncio.Future[None] | None = None
        self._closed = False

    def take(self) -> StudyAppService | None:
        """The warm process, if one is up (the caller attaches it); a new one is started.
        Never waits, so the caller's check of the cap and its count of tabs stay together."""
        service, self.service = self.service, None
        if service is not None and not service.alive:
            self._reaped = asyncio.ensure_future(service.stop())  # ended by itself
            service = None
        self.refill()
        return service

    def refill(self) -> None:
        """Start a spare in the background unless one is up or starting."""
        if self._closed or self.service is not None:
            return
        if self._refill is not None and not self._refill.done():
            return
        self._refill = asyncio.ensure_future(self._start())

    async def _start(self) -> None:
        """One new spare, drawn at `SPARE_SIZE` into nowhere."""
        service = StudyAppService(
            self.argv,
            write_bytes=_discard,
            write_str=_discard,
            close=_discard,
            download_manager=self.download_manager,
        )
        service.prelude = bytearray()
        try:
            await service.start(*SPARE_SIZE)
        except OSError as error:
            log.info("could not start a spare door: %s", error)
            return
        if self._closed:
            await service.stop()
            return
        self.service = service
        log.info("spare door started (process %s)", service.pid)
        self._ready = asyncio.ensure_future(self._log_ready(service))

    @staticmethod
    async def _log_ready(service: StudyAppService) -> None:
        """Log once a spare has drawn (the page will show its screen at once)."""
        with contextlib.suppress(TimeoutError):
            await asyncio.wait_for(service.first_frame.wait(), SPARE_READY_TIMEOUT)
            log.info("spare door ready (process %s)", service.pid)

    async def close(self) -> None:
        """Stop the spare and any spare being started (the server is going)."""
        self._closed = True
        if self._ready is not None:
            self._ready.cancel()
        for pending in (self._refill, self._reaped):
            if pending is not None:
                with contextlib.suppress(BaseException):
                    await pending
        service, self.service = self.service, None
        if service is not None:
            await service.stop()
