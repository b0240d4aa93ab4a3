"""The App's round worker and the ways out of the app while it may run (quit, SIGHUP, ctrl+c).

A mixin of `WumpusApp`, kept apart so each file holds one job. The worker belongs to the App
(a screen's workers die with the screen), polls cancellation through `should_stop`, posts
progress at a bounded rate, and never touches a widget: only the handlers here change state.
Leaving stops the worker before the lock is released, and a failure's traceback goes to a
private log file, never onto the screen.
"""

from __future__ import annotations

import asyncio
import contextlib
import sys
import threading
import time
import traceback
from typing import TYPE_CHECKING, Any

from textual import work
from textual.worker import Worker, WorkerState, get_current_worker

from wumpus_tui.error_log import log_failure, redact_text
from wumpus_tui.messages import (
    ProgressInfo,
    RoundCancelled,
    RoundFailed,
    RoundFinished,
    RoundProgressed,
    RoundSaved,
)

if TYPE_CHECKING:
    from engine.session import OpenSession, Session, SessionStore

PROGRESS_INTERVAL = 0.05
"""Seconds between two progress messages from the worker (at most 20 a second)."""

WARM_MODULES = ("torch", "scipy.stats", "engine.irl", "engine.attribution", "engine.loop")
"""What a round imports; loaded ahead by `warm_up`."""

STOP_TIMEOUT = 2.0
"""Seconds quitting waits for the round's thread to stop before it shuts the thread out."""
HANGUP_EXIT_CODE = 128 + 1
"""The exit code after SIGHUP (signal 1) once the session is saved."""


class RoundGate:
    """One round thread's way to the session file: refused once the session is closed.

    Why: Textual reports a cancelled thread worker finished at once while its thread still
    runs, so the App waits on `done` (set when the thread returns) and closes the gate before
    it releases the lock; a save that comes later is dropped instead of writing unlocked.
    """

    def __init__(self, open_session: OpenSession) -> None:
        self.open_session = open_session
        self.done = threading.Event()
        self.last_saved: Session | None = None
        self._adopted = True
        self._lock = threading.Lock()
        self._closed = False

    def save(self, store: SessionStore, snapshot: Session) -> bool:
        """Write `snapshot` unless the gate is closed; True when it was written."""
        with self._lock:
            if self._closed:
                return False
            store.save(snapshot, path=self.open_session.path)
            self.last_saved, self._adopted = snapshot, False
            return True

    def adopted(self, snapshot: Session | None = None) -> None:
        """The App took `snapshot` as its copy (None: the final one, newer than every save)."""
        with self._lock:
            if snapshot is None or snapshot is self.last_saved:
                self._adopted = True

    def close(self) -> Session | None:
        """Refuse every later save (waits for one in progress).

        Returns the last snapshot written if the App has not adopted it yet (its message is
        still queued), else None: the App's copy is then the newest.
        """
        with self._lock:
            self._closed = True
            return None if self._adopted else self.last_saved


class RoundWork:
    """Start, cancel and follow the round pipeline, and leave the app (mixed into the App)."""

    _round_gate: RoundGate | None = None
    """The running (or last) round thread's gate to the session file."""
    _cancel_asked: bool = False
    """The "Cancel the training?" question is open (the round may finish under it)."""

    @work(thread=True, exit_on_error=False, group="warm-up")
    def warm_up(self) -> None:
        """Import the training stack in the background while the user reads and plays."""
        import importlib

        for name in WARM_MODULES:
            try:
                importlib.import_module(name)
            except Exception:  # a missing optional part shows when the round runs
                return

    @property
    def round_running(self) -> bool:
        """True while the round pipeline runs in its worker."""
        return any(w.group == "round" and not w.is_finished for w in self.workers)

    def start_round(self) -> None:
        """Train the current round in the App's worker (it outlives the training screen)."""
        from engine.session import session_status

        if self.current is None or self.round_running:
            return
        self.latest_progress = None
        self.refuse_round_saves()  # a cancelled thread that still runs must not write now
        self._round_gate = RoundGate(self.current)
        self._round_worker(self._round_gate, session_status(self.current.session).round)

    def refuse_round_saves(self) -> None:
        """Shut the round thread out of the session file (before the lock is released)."""
        gate = self._round_gate
        if gate is not None:
            gate.close()

    async def stop_round(self, timeout: float = STOP_TIMEOUT) -> None:
        """Cancel the round, wait up to `timeout` s for its thread, then shut it out.

        The last snapshot the thread saved becomes the App's copy (its message may not have
        been handled yet), so the final save never puts an older copy over it.
        """
        gate = self._round_gate
        if gate is None:
            return
        self.cancel_round()
        if not gate.done.is_set():
            await asyncio.to_thread(gate.done.wait, timeout)
        snapshot = gate.close()
        if snapshot is not None and self.current is gate.open_session:
            self.current.session = snapshot

    @work(thread=True, exclusive=True, exit_on_error=False, group="round")
    def _round_worker(self, gate: RoundGate, round_index: int) -> None:
        """Run the pipeline, then say the thread is done (quitting waits for that)."""
        try:
            self._run_round(gate, round_index)
        finally:
            gate.done.set()

    def _run_round(self, gate: RoundGate, round_index: int) -> None:
        """Run the pipeline; post progress at a bounded rate; never touch a widget."""
        from engine.errors import Cancelled

        open_session = gate.open_session
        worker = get_current_worker()
        losses: list[float] = []
        last = {"time": 0.0, "stage": ""}

        def progress(info: ProgressInfo) -> None:
            if info.loss is not None:
                losses.append(float(info.loss))
            now = time.monotonic()
            if (
                info.stage != last["stage"]
                or info.fraction >= 1.0
                or now - last["time"] >= PROGRESS_INTERVAL
            ):
                last.update(time=now, stage=info.stage)
                self.post_message(RoundProgressed(info, tuple(losses)))

        def save(snapshot: Any) -> None:
            # The store is thread-safe; the App adopts the snapshot on its own thread. Once
            # the session is closed the save is dropped: the lock may belong to another app.
            if gate.save(self.store, snapshot):
                self.post_message(RoundSaved(snapshot))

        try:
            result = self.round_runner(
                open_session.session,
                explainer_settings=self.explainer_settings,
                progress=progress,
                should_stop=lambda: worker.is_cancelled,
                save=save,
            )
        except Cancelled:
            self.post_message(RoundCancelled(round_index))
            return
        except Exception as error:  # shown on the error screen, not a crash
            self.post_message(RoundFailed(round_index, error, traceback.format_exc()))
            return
        self.post_message(RoundFinished(round_index, result))

    def cancel_round(self) -> None:
        """Ask the worker to stop at its next check (the pipeline saves what is finished)."""
        self.workers.cancel_group(self, "round")

    def on_round_progressed(self, message: RoundProgressed) -> None:
        """Keep the latest progress and show it on the training screen."""
        self.latest_progress = (message.info, message.losses)
        for screen in self.screen_stack:
            if hasattr(screen, "show_progress"):
                screen.show_progress(message.info, message.losses)

    def on_round_saved(self, message: RoundSaved) -> None:
        """Adopt the snapshot the worker saved (the UI's copy is only changed here)."""
        if self.current is not None and message.session.id == self.current.session.id:
            self.current.session = message.session
            if self._round_gate is not None:
                self._round_gate.adopted(message.session)

    def on_round_finished(self, message: RoundFinished) -> None:
        """Adopt the final session and show the results (the pipeline has saved them)."""
        if self.current is None or message.session.id != self.current.session.id:
            return
        self.current.session = message.session
        if self._round_gate is not None:
            self._round_gate.adopted()
        if not self._quitting:
            asked = self._cancel_asked
            self._cancel_asked = False  # the question is closed with the training screen
            self.show_phase()
            if asked:
                self.show_finished_before_cancel()

    def show_finished_before_cancel(self) -> None:
        """Say, until it is read, that the round had finished before a cancel could stop it."""
        from wumpus_tui.screens.notice import NoticeScreen

        self.push_screen(
            NoticeScreen(
                "Training had already finished",
                "The round finished before it could be cancelled, so nothing was cancelled. "
                "These are its results; everything is saved.",
            )
        )

    def on_round_cancelled(self, message: RoundCancelled) -> None:
        """Tell the training screen; everything finished so far is saved."""
        for screen in self.screen_stack:
            if hasattr(screen, "show_cancelled"):
                screen.show_cancelled()

    def on_round_failed(self, message: RoundFailed) -> None:
        """Explain the failure in plain words; the traceback goes to the log, not the screen.

        Why: a traceback means nothing to a demonstrator and may show paths or data; whoever
        helps them finds it in the log. Errors raised on purpose (`WumpusError`) say what
        went wrong in words, so their message is shown.
        """
        from engine.errors import WumpusError

        for screen in self.screen_stack:
            if hasattr(screen, "show_cancelled"):
                screen.show_cancelled(failed=True)
        where = log_failure(
            self.store.folder, f"Round {message.round_index} failed:\n{message.details}"
        )
        if self._quitting:
            return
        if isinstance(message.error, WumpusError):
            what = redact_text(str(message.error))
        else:
            what = "Something unexpected went wrong while the agent was learning."
        self.show_error(
            "Training stopped with an error",
            f"{what}\n\n{where}\n\nYour demonstrations are saved. Press Enter on the "
            "training screen to try again, or q to save and quit.",
        )

    # -- leaving --------------------------------------------------------------------------

    async def save_for_exit(self) -> str | None:
        """Take in what screens hold, stop the round worker, save; the failure or None.

        Why this order: typed answers live in widgets until collected, and the worker must
        have stopped (or been shut out) before the last save and the lock's release.
        """
        if self.current is None:
            return None
        for screen in self.screen_stack:
            collect = getattr(screen, "collect_into_session", None)
            if collect is not None:
                collect()
        await self.stop_round()
        return self.try_save()

    async def action_quit(self) -> None:
        """Save and quit (q and ctrl+q); if the save fails, ask before quitting without it."""
        if self._quitting or self._asking_to_quit:
            return
        self._quitting = True
        error = await self.save_for_exit()
        if error is None:
            from wumpus_tui.farewell import farewell_text, session_screen

            self.farewell = farewell_text(self.session, session_screen(self.screen_stack))
            self.close_session()
            self.exit(0)
            return
        self._quitting = False
        self._asking_to_quit = True
        from wumpus_tui.screens.confirm import ConfirmScreen

        def answered(quit_anyway: bool | None) -> None:
            self._asking_to_quit = False
            if quit_anyway:
                self._quitting = True
                self.close_session()
                self.exit(1, return_code=1)

        self.push_screen(
            ConfirmScreen(
                "Quit without saving?",
                f"Your latest changes could not be saved.\n\n{error}\n\nEverything saved "
                "before is kept. Stay, free some space and quit again, or quit now and lose "
                "the unsaved part.",
                yes="Quit without saving",
                no="Stay",
            ),
            answered,
        )

    def _on_hangup(self) -> None:
        """SIGHUP (the SSH connection dropped): save and leave, on the event loop."""
        self.call_later(self._hang_up)

    async def _hang_up(self) -> None:
        """Save and exit; nobody can be asked, so a failed save goes to stderr and the log."""
        self._quitting = True
        error = await self.save_for_exit()
        if error is not None:
            report = f"wumpus-tui: error: the session could not be saved at hangup: {error}"
            log_failure(self.store.folder, report)
            with contextlib.suppress(Exception):
                print(report, file=sys.__stderr__, flush=True)
        self.close_session()
        # 128 + SIGHUP, as a shell reports a process the hangup ended: scripts and ssh wrappers
        # must not read a dropped connection as a clean exit (issue 13). 1: not even saved.
        code = HANGUP_EXIT_CODE if error is None else 1
        self.exit(code, return_code=code)

    def action_interrupt(self) -> None:
        """ctrl+c: ask whether to cancel the running work; otherwise do nothing."""
        from wumpus_tui.screens.confirm import ConfirmScreen

        if isinstance(self.screen, ConfirmScreen):
            return
        if not self.round_running:
            self.notify(
                "Nothing is running, so there is nothing to cancel. To leave, press q: "
                "your work is saved.",
                title="Ctrl+C",
            )
            return
        self._cancel_asked = True

        def answered(cancel: bool | None) -> None:
            self._cancel_asked = False
            if not cancel:
                return
            if not self.round_running:  # it finished while the question was open
                self.show_finished_before_cancel()
                return
            self.cancel_round()
            stopping = getattr(self.screen, "show_stopping", None)
            if stopping is not None:
                stopping()

        self.push_screen(
            ConfirmScreen(
                "Cancel the training?",
                "Your demonstrations are saved either way. Training can be started again.",
                yes="Cancel training",
                no="Keep training",
            ),
            answered,
        )

    def on_worker_state_changed(self, event: Worker.StateChanged) -> None:
        """Refresh the footer's keys when the round worker starts or stops."""
        started_or_ended = event.state != WorkerState.PENDING
        # No screens are left while the app shuts down.
        if event.worker.group == "round" and started_or_ended and self.screen_stack:
            self.refresh_bindings()
