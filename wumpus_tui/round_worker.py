"""The App's round worker: runs the round pipeline in a thread and posts each new session.

A component the App owns (a screen's workers die with the screen). The thread never writes a
file and never touches a widget: it posts every session the pipeline yields (`RoundAdvanced`)
and the App saves it on its own thread, the one writer. The newest session is also kept in the
run's `RoundRun`, a small thread-safe holder, because quitting must save it while its message
may still be queued. A run the App stopped listening to (the session was closed) is ignored.

The thread is a daemon thread of its own, not a Textual thread worker: those run in asyncio's
default executor, which the interpreter waits for at exit, so a stage that had not yet
stopped kept the process alive (blank, with no terminal) after the App had saved and left.
Leaving waits `STOP_TIMEOUT` for the thread; every stage checks `should_stop` well within it.
"""

from __future__ import annotations

import asyncio
import threading
import traceback
from functools import partial
from typing import TYPE_CHECKING

from wumpus_tui.error_log import log_failure, redact_text
from wumpus_tui.messages import (
    RoundAdvanced,
    RoundCancelled,
    RoundFailed,
    RoundFinished,
    RoundProgressed,
)
from wumpus_tui.screens import FollowsRound

if TYPE_CHECKING:
    from engine.explanation import ExplainerSettings
    from engine.session import OpenSession, Session
    from engine.stages import RoundProgress
    from wumpus_tui.app import WumpusApp
    from wumpus_tui.pipeline import RoundRunner

STOP_TIMEOUT = 1.0
"""Seconds leaving waits for the round's thread to stop before it stops listening to it
(every stage answers `should_stop` within a fraction of it: evaluation in chunks, learning per
iteration, the explainer's exchange in slices)."""

WARM_MODULES = ("torch", "scipy.stats", "engine.irl", "engine.attribution", "engine.loop")
"""What a round imports; loaded ahead by `warm_up`."""


class RoundRun:
    """One run of the round pipeline, shared by its thread and the App.

    The thread `offer`s each session it yields and sets `done` when it returns; the App
    `close`s the run when it stops listening (after that nothing of this run is written).
    """

    def __init__(self, open_session: OpenSession, round_index: int) -> None:
        self.open_session = open_session
        """The open session the run started from (its lock guards every save of it)."""
        self.round_index = round_index
        self.done = threading.Event()
        """Set when the thread has returned."""
        self.thread: threading.Thread | None = None
        """The thread that runs it (started just after the App's current message)."""
        self.stop_asked = threading.Event()
        """Set by the App to ask the thread to stop at its next `should_stop` check."""
        self.closed = False
        """The App no longer listens (changed on the App's thread only)."""
        self._latest: Session | None = None
        self._lock = threading.Lock()

    def offer(self, session: Session) -> None:
        """The thread's newest session (called before its message is posted)."""
        with self._lock:
            self._latest = session

    @property
    def latest(self) -> Session | None:
        """The newest session the pipeline yielded (None before its first stage finished)."""
        with self._lock:
            return self._latest


class RoundWorker:
    """Starts, cancels and stops the round pipeline's thread; the App handles its messages."""

    def __init__(self, app: WumpusApp) -> None:
        self._app = app
        self.run: RoundRun | None = None
        """The run the App listens to (None before the first, or once closed)."""
        self.latest_progress: tuple[RoundProgress, tuple[float, ...]] | None = None
        """The last progress event and the losses so far (a training screen shown late)."""
        self._threads: list[threading.Thread] = []

    @property
    def running(self) -> bool:
        """True while the listened run's thread works and has not been asked to stop."""
        run = self.run
        return run is not None and not run.done.is_set() and not run.stop_asked.is_set()

    @property
    def thread_alive(self) -> bool:
        """Whether any round thread (listened to or not) has yet to return."""
        return any(thread.is_alive() for thread in self._threads)

    def listens(self, run: RoundRun) -> bool:
        """Whether a message of `run` still counts (the current, open run)."""
        return run is self.run and not run.closed

    def start(
        self,
        open_session: OpenSession,
        round_index: int,
        runner: RoundRunner,
        explainer_settings: ExplainerSettings | None,
    ) -> RoundRun:
        """Run the round of `open_session` in a thread of its own (a daemon thread)."""
        self.cancel()  # one round at a time: an older thread stops, and is not listened to
        self.close()
        self.latest_progress = None
        run = RoundRun(open_session, round_index)
        self.run = run
        self._threads = [thread for thread in self._threads if thread.is_alive()]
        thread = threading.Thread(
            target=partial(self._work, run, open_session.session, runner, explainer_settings),
            name="wumpus-round",
            daemon=True,
        )
        self._threads.append(thread)
        run.thread = thread
        # After the message being handled, as Textual starts a worker: the screen that
        # follows the round (pushed just before) mounts before a fast round can finish.
        self._app.call_next(thread.start)
        self._refresh_keys()
        return run

    def cancel(self) -> None:
        """Ask the thread to stop at its next check (finished stages are already posted)."""
        if self.run is not None:
            self.run.stop_asked.set()
            self._refresh_keys()

    def _refresh_keys(self) -> None:
        """The footer's keys follow whether a round runs (no screens while shutting down)."""
        if self._app.screen_stack:
            self._app.refresh_bindings()

    def close(self) -> None:
        """Stop listening to the current run: nothing it posts later is saved or shown."""
        if self.run is not None:
            self.run.closed = True
            self.run = None

    async def stop(self, timeout: float = STOP_TIMEOUT) -> Session | None:
        """Cancel the run, wait up to `timeout` s for its thread, then stop listening.

        Returns the newest session the run yielded (its message may still be queued), for
        the App to save; None when no run is listened to or it yielded nothing.
        """
        run = self.run
        if run is None or run.closed:
            return None
        self.cancel()
        started = run.thread is None or run.thread.ident is not None
        if started and not run.done.is_set():  # one not started stops at its first check
            await asyncio.to_thread(run.done.wait, timeout)
        self.close()
        return run.latest

    # -- the App's handlers of the worker's messages (on the App's thread) ----------------

    def _following(self) -> list[FollowsRound]:
        return [screen for screen in self._app.screen_stack if isinstance(screen, FollowsRound)]

    def progressed(self, message: RoundProgressed) -> None:
        """Keep the latest progress and show it on the training screen."""
        if not self.listens(message.run):
            return
        self.latest_progress = (message.info, message.losses)
        for screen in self._following():
            screen.show_progress(message.info, message.losses)

    async def advanced(self, message: RoundAdvanced) -> None:
        """Save the stage's session to the run's open session and make it the open one.

        The write runs in a thread, off the event loop (a 16x16 session takes ~80 ms to
        encode and write); the App handles its messages one at a time, so the next stage,
        the results or a quit wait for it, and the handle refuses a save once it is closed.
        """
        run = message.run
        if not self.listens(run):
            return
        from engine.session import SessionError

        try:
            await asyncio.to_thread(run.open_session.save, message.session)
        except (SessionError, OSError) as error:
            if not self.listens(run):
                return  # the session was closed meanwhile: nothing of this run is kept
            # Not on disk: the round stops here, as if the stage had failed.
            self.cancel()
            self.close()
            self._failed(run.round_index, error, f"{type(error).__name__}: {error}")

    def finished(self, message: RoundFinished) -> None:
        """Every stage is saved: show the results (and a cancel that came too late)."""
        if not self.listens(message.run):
            return
        self.close()
        self._refresh_keys()
        exits = self._app.exits
        if not exits.quitting:
            asked = exits.cancel_asked
            exits.cancel_asked = False  # the question is closed with the training screen
            self._app.show_phase()
            if asked:
                exits.finished_before_cancel()

    def cancelled(self, message: RoundCancelled) -> None:
        """Tell the training screen; everything finished so far is saved."""
        if not self.listens(message.run):
            return
        self._refresh_keys()
        for screen in self._following():
            screen.show_cancelled()

    def failed(self, message: RoundFailed) -> None:
        """Explain the failure in plain words; the traceback goes to the log. The run is
        over (every stage it finished was posted, and saved, before this message)."""
        if self.listens(message.run):
            self.close()
            self._failed(message.run.round_index, message.error, message.details)

    def _failed(self, round_index: int, error: BaseException, details: str) -> None:
        """Why: a traceback means nothing to a demonstrator and may show paths or data;
        whoever helps them finds it in the log. Errors raised on purpose (`WumpusError`) say
        what went wrong in words, so their message is shown."""
        from engine.errors import WumpusError

        app = self._app
        self._refresh_keys()
        for screen in self._following():
            screen.show_cancelled(failed=True)
        where = log_failure(app.log_folder, f"Round {round_index} failed:\n{details}")
        if app.exits.quitting:
            return
        if isinstance(error, WumpusError):
            what = redact_text(str(error))
        else:
            what = "Something unexpected went wrong while the agent was learning."
        app.show_error(
            "Training stopped with an error",
            f"{what}\n\n{where}\n\nYour demonstrations are saved. Press Enter on the "
            "training screen to try again, or q to save and quit.",
        )

    # -- the thread --------------------------------------------------------------------------

    def _work(
        self,
        run: RoundRun,
        session: Session,
        runner: RoundRunner,
        explainer_settings: ExplainerSettings | None,
    ) -> None:
        """The thread: run the pipeline and post what it yields; never touch a widget."""
        from engine.errors import Cancelled

        app = self._app
        losses: list[float] = []

        def progress(info: RoundProgress) -> None:
            # The engine throttles (`RoundOptions.progress_interval`): every event is shown.
            if info.loss is not None:
                losses.append(float(info.loss))
            app.post_message(RoundProgressed(run, info, tuple(losses)))

        try:
            stages = runner(
                session,
                explainer_settings=explainer_settings,
                progress=progress,
                should_stop=run.stop_asked.is_set,
            )
            for advanced in stages:
                run.offer(advanced)
                app.post_message(RoundAdvanced(run, advanced))
        except Cancelled:
            app.post_message(RoundCancelled(run))
        except Exception as error:  # shown on the error screen, not a crash
            app.post_message(RoundFailed(run, error, traceback.format_exc()))
        else:
            app.post_message(RoundFinished(run))
        finally:
            run.done.set()


def start_warm_up() -> threading.Thread:
    """Start `warm_up` in a daemon thread (an import under way never holds the exit)."""
    thread = threading.Thread(target=warm_up, name="wumpus-warm-up", daemon=True)
    thread.start()
    return thread


def warm_up() -> None:
    """Import the training stack (run in a thread while the user reads and plays)."""
    import importlib

    for name in WARM_MODULES:
        try:
            importlib.import_module(name)
        except Exception:  # a missing optional part shows when the round runs
            return
