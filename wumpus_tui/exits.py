"""The ways out of the app while a round may run: q and ctrl+q, SIGHUP and SIGTERM (or a
terminal that went away), and ctrl+c's question.

A component the App owns, apart from it so the App's file keeps to its one job. Leaving stops
the round's thread (bounded by `STOP_TIMEOUT`) before the App's last save and the lock's
release; the App saves, never the thread. One exit's save at a time: a signal that comes
while a quit saves waits for it (two saves of one file at once would race on its temporary).
"""

from __future__ import annotations

import asyncio
import contextlib
import sys
from typing import TYPE_CHECKING

from wumpus_tui.error_log import log_failure
from wumpus_tui.screens import FollowsRound, HoldsTypedInterview

if TYPE_CHECKING:
    from wumpus_tui.app import WumpusApp

HANGUP_EXIT_CODE = 128 + 1
"""The exit code after SIGHUP (signal 1), or a terminal that went away, once saved."""
TERMINATED_EXIT_CODE = 128 + 15
"""The exit code after SIGTERM (signal 15) once the session is saved and the terminal
restored: what a shell reports for a process SIGTERM ended, so a service manager still sees
that it was stopped; 1 if the save failed."""


class Exits:
    """Quit, hang up, and ask before cancelling the round (the App's actions call these)."""

    def __init__(self, app: WumpusApp) -> None:
        self._app = app
        self.quitting = False
        """A quit or hangup is under way: round messages no longer change the screen."""
        self._asking_to_quit = False
        self.cancel_asked = False
        """The "Cancel the training?" question is open (the round may finish under it)."""
        self._unasked: str | None = None
        """The signal (or hangup) the app is leaving for, once one came."""
        self._saving = asyncio.Lock()
        self._exited = False

    @property
    def left_unasked(self) -> bool:
        """The app is leaving (or left) for a signal or a terminal gone, not for a key."""
        return self._unasked is not None

    async def save_for_exit(self) -> str | None:
        """Stop the round's thread, take in what screens hold typed, save; the failure or None.

        Why this order: the thread must have stopped (or be no longer listened to) before
        the last save and the lock's release, and typed answers live in widgets until taken.
        """
        app = self._app
        if app.session is None:
            return None
        await app.stop_round()
        for screen in app.screen_stack:  # typed answers (the interview) join the session
            session = app.session
            if isinstance(screen, HoldsTypedInterview) and session is not None:
                typed = screen.typed_interview(session)
                if typed is not None:
                    app.replace_session(session.changed(interview=typed))
        return await app.writer.save()

    async def quit(self) -> None:
        """Save and quit (q and ctrl+q); if the save fails, ask before quitting without it."""
        app = self._app
        if self.quitting or self._asking_to_quit:
            return
        self.quitting = True
        async with self._saving:
            if self._exited:
                return
            error = await self.save_for_exit()
            self._exited = error is None
        if error is None:
            from wumpus_tui.farewell import farewell_text, session_screen

            words = app.door.farewell if app.door is not None else farewell_text
            app.farewell = words(app.session, session_screen(app.screen_stack))
            app.close_session()
            app.exit(0)
            return
        self.quitting = False
        self._asking_to_quit = True
        from wumpus_tui.screens.confirm import ConfirmScreen

        def answered(quit_anyway: bool | None) -> None:
            self._asking_to_quit = False
            if quit_anyway:
                self.quitting = True
                app.close_session()
                app.exit(1, return_code=1)

        app.push_screen(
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

    async def hang_up(self) -> None:
        """SIGHUP or a terminal gone: save and exit (128 + 1, as a shell reports a process the
        hangup ended: scripts and ssh wrappers must not read a dropped connection as a clean
        exit)."""
        await self._leave_unasked("hangup", HANGUP_EXIT_CODE)

    async def terminate(self) -> None:
        """SIGTERM: save, restore the terminal (Textual's shutdown does) and exit 143."""
        await self._leave_unasked("SIGTERM", TERMINATED_EXIT_CODE)

    async def _leave_unasked(self, why: str, code: int) -> None:
        """Save and exit with `code`; nobody is asked (nobody may be there), so a failed save
        goes to stderr and the log, and the exit code is 1. Once only: a hangup after SIGTERM
        changes nothing."""
        app = self._app
        if self._unasked is not None:
            return
        self._unasked = why
        self.quitting = True
        async with self._saving:
            if self._exited:  # a quit saved and left while this waited
                return
            error = await self.save_for_exit()
            self._exited = True
        if error is not None:
            report = f"wumpus-tui: error: the session could not be saved at {why}: {error}"
            log_failure(app.log_folder, report)
            with contextlib.suppress(Exception):
                print(report, file=sys.__stderr__, flush=True)
        app.close_session()
        code = code if error is None else 1
        app.exit(code, return_code=code)

    def interrupt(self) -> None:
        """ctrl+c: ask whether to cancel the running work; otherwise say nothing runs."""
        from wumpus_tui.screens.confirm import ConfirmScreen

        app = self._app
        if isinstance(app.screen, ConfirmScreen):
            return
        if not app.round_running:
            app.notify(
                "Nothing is running, so there is nothing to cancel. To leave, press q: "
                "your work is saved.",
                title="Ctrl+C",
            )
            return
        self.cancel_asked = True

        def answered(cancel: bool | None) -> None:
            self.cancel_asked = False
            if not cancel:
                return
            if not app.round_running:  # it finished while the question was open
                self.finished_before_cancel()
                return
            app.cancel_round()
            screen = app.screen
            if isinstance(screen, FollowsRound):
                screen.show_stopping()

        app.push_screen(
            ConfirmScreen(
                "Cancel the training?",
                "Your demonstrations are saved either way. Training can be started again.",
                yes="Cancel training",
                no="Keep training",
            ),
            answered,
        )

    def finished_before_cancel(self) -> None:
        """Say, until it is read, that the round had finished before a cancel could stop it."""
        from wumpus_tui.screens.notice import NoticeScreen

        self._app.push_screen(
            NoticeScreen(
                "Training had already finished",
                "The round finished before it could be cancelled, so nothing was cancelled. "
                "These are its results; everything is saved.",
            )
        )
