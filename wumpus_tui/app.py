"""The Textual app: the App that holds the open session and decides which screen comes next.

The App holds what must outlive a screen (the workspace with the open session and its lock,
the round worker) and is the session's one writer: screens post what the user did
(`session_edits`), the round worker posts each new session, and only the App saves (through
the Textual-free `Workspace`). It picks the screen the session's status calls for, so a resume
lands where the user left. `factory.py` builds it.
"""

from __future__ import annotations

import asyncio
import contextlib
import signal
import threading
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar

from textual import events, on
from textual.app import App
from textual.binding import Binding, BindingType
from textual.driver import Driver
from textual.message import Message
from textual.screen import Screen

from wumpus_tui.exits import Exits
from wumpus_tui.round_worker import RoundWorker, start_warm_up
from wumpus_tui.screens import ListsSessions
from wumpus_tui.session_edits import SessionEdit, SessionWriter
from wumpus_tui.theme import DEFAULT_THEME, HIGH_CONTRAST, HIGH_CONTRAST_THEME, UISettings
from wumpus_tui.workspace import Workspace

if TYPE_CHECKING:
    from engine.session import OpenSession, Session, SessionStore
    from engine.stages import RoundProgress
    from wumpus_tui import messages
    from wumpus_tui.factory import AppOptions
    from wumpus_tui.pipeline import RoundRunner

# engine modules are imported inside the methods that use them, after the first frame
# (DESIGN §2: the first frame must not wait for pydantic models, gymnasium or torch).


class WumpusApp(App[int]):
    """Wumpus TUI: demonstrate, train, read the explanation, correct, repeat."""

    CSS_PATH = "app.tcss"
    TITLE = "Wumpus TUI"
    ENABLE_COMMAND_PALETTE = False
    BINDINGS: ClassVar[list[BindingType]] = [
        # Replaces Textual's own ctrl+q (a priority binding that would quit without saving).
        Binding("ctrl+q", "quit", "Save & quit", show=False, priority=True),
        Binding("q", "quit", "Save & quit"),
        Binding("ctrl+c", "interrupt", "Cancel work", show=False, priority=True),
        Binding("question_mark", "help", "Help", key_display="?"),
        # Where a text field takes `?` as a letter, F1 still opens help (not in the footer,
        # which would then show `?` on screens where it types).
        Binding("f1", "help", "Help", show=False),
        Binding("f2,ctrl+t", "toggle_contrast", "Contrast"),
        # The same keys off the footer below 80 columns, where the footer has no room for it.
        Binding("f2,ctrl+t", "contrast_off_footer", "Contrast", show=False),
    ]

    def __init__(self, sessions_dir: Path | None, options: AppOptions) -> None:
        """`options` are what `make_app` was given (tests inject fakes through them)."""
        super().__init__()
        self.options = options
        self.door = options.door
        """A study participant's door (`study join`), or None for the ordinary app."""
        self.workspace = Workspace(sessions_dir, store=options.store, clock=options.clock)
        self.rounds = RoundWorker(self)
        self.exits = Exits(self)
        self.writer = SessionWriter(self)
        self.explainer_settings = options.explainer_settings
        self.seed = options.seed
        self.clock = options.clock
        self.examples_dir = options.examples_dir
        self.settings_path = options.settings_path
        self.replay_autoplay = options.replay_autoplay
        self.ui_settings = UISettings.load(options.settings_path)
        self.first_frame_shown = False
        self._size_class = "normal"
        self.warm_up_thread: threading.Thread | None = None
        """The thread importing the training stack (None when `warm_up` is off)."""
        self.farewell: str | None = None
        """Printed by `run_app` after a quit that saved: where the session stands."""

    @property
    def store(self) -> SessionStore:
        """The sessions folder (built on first use, after the first frame)."""
        return self.workspace.store

    @property
    def round_runner(self) -> RoundRunner:
        """The round pipeline (the engine's unless a test injected one)."""
        if self.options.round_runner is not None:
            return self.options.round_runner
        from wumpus_tui.pipeline import default_round_runner

        return default_round_runner

    # -- start-up ----------------------------------------------------------------------------

    def get_default_screen(self) -> Screen:
        """The home screen is the bottom of the stack: every "back to home" pops to it (a
        study's door has none: its code screen is the bottom)."""
        if self.door is not None:
            return self.door.first_screen()
        from wumpus_tui.screens.home import HomeScreen

        return HomeScreen()

    def get_driver_class(self) -> type[Driver]:
        """Textual's driver, but on Linux and macOS one that notices a vanished terminal."""
        driver_class = super().get_driver_class()
        from textual.drivers.linux_driver import LinuxDriver

        if driver_class is LinuxDriver:
            from wumpus_tui.terminal_driver import TerminalDriver

            return TerminalDriver
        return driver_class

    def on_mount(self) -> None:
        """Register the high-contrast theme, apply the remembered one, open `--session`."""
        self.register_theme(HIGH_CONTRAST)
        self.theme = self.ui_settings.theme
        if self.options.handle_signals:
            loop = asyncio.get_running_loop()
            for number, handler in self._signal_handlers().items():
                with contextlib.suppress(NotImplementedError, RuntimeError, ValueError):
                    loop.add_signal_handler(number, handler)
        if self.options.session is not None:
            self.open_session(self.options.session)
        self.check_size(self.size.width, self.size.height)

    def on_ready(self, event: events.Ready) -> None:
        """The first frame is up: tell a test or benchmark, fill the home lists, warm up."""
        self.first_frame_shown = True
        if self.options.on_ready is not None:
            self.options.on_ready(self)
        if isinstance(home := self.screen_stack[0], ListsSessions):
            home.refresh_entries()
        if self.options.warm_up:  # the training stack loads while the user reads and plays
            self.warm_up_thread = start_warm_up()

    def on_unmount(self) -> None:
        """Remove the signal handlers (the loop outlives the app in tests)."""
        if self.options.handle_signals:
            for number in self._signal_handlers():
                with contextlib.suppress(Exception):
                    asyncio.get_running_loop().remove_signal_handler(number)

    def _signal_handlers(self) -> dict[int, Any]:
        """SIGHUP (the terminal or SSH connection went away) and SIGTERM (systemd, docker
        stop, a closed SSH session's parent): each saves and leaves, on the event loop."""
        return {
            signal.SIGHUP: lambda: self.call_later(self.exits.hang_up),
            signal.SIGTERM: lambda: self.call_later(self.exits.terminate),
        }

    def on_terminal_driver_closed(self, message: Message) -> None:
        """`TerminalDriver.Closed`: the terminal hung up (with or without a SIGHUP to this
        process): save and leave as after SIGHUP."""
        self.call_later(self.exits.hang_up)

    # -- size --------------------------------------------------------------------------------

    def on_resize(self, event: events.Resize) -> None:
        """Show or hide the "window too small" notice."""
        self.check_size(event.size.width, event.size.height)

    def check_size(self, width: int, height: int) -> None:
        """Follow the terminal's size: the stylesheet's size class, the "too small" notice."""
        from wumpus_tui.screens.too_small import follow_size, size_class

        size = size_class(width, height)
        changed, self._size_class = size != self._size_class, size
        follow_size(self, changed, width, height)

    @property
    def size_class(self) -> str:
        """'small' (below 80x24), 'normal' or 'large' (from 110x36): layouts follow it."""
        return self._size_class

    # -- navigation --------------------------------------------------------------------------

    def goto(self, screen: Screen) -> None:
        """Make `screen` the one session screen above home (modals and notices closed)."""
        while len(self.screen_stack) > 2:
            self.pop_screen()
        if len(self.screen_stack) == 2:
            self.switch_screen(screen)
        else:
            self.push_screen(screen)
        self.call_after_refresh(lambda: self.check_size(self.size.width, self.size.height))

    def go_home(self) -> None:
        """Close the session and return to the home screen (a participant has none:
        leaving saves and quits)."""
        if self.door is not None:
            self.action_quit()
            return
        self.close_session()
        while len(self.screen_stack) > 1:
            self.pop_screen()
        if isinstance(home := self.screen, ListsSessions):
            home.refresh_entries()

    def show_error(self, title: str, message: str, details: str = "") -> None:
        """A friendly error dialog; closing it changes nothing."""
        from wumpus_tui.screens.error import ErrorScreen

        self.push_screen(ErrorScreen(title, message, details))

    def show_phase(self) -> None:
        """Show the screen the open session's status calls for (the resume rule)."""
        from engine.session import session_status
        from wumpus_tui.screens import for_status

        session = self.session
        if session is None:
            self.go_home()
            return
        status = session_status(session)
        door = self.door
        self.goto(door.screen_for(session, status) if door else for_status(session, status))
        if status.phase == "training" and not self.round_running:
            self.start_round()

    # -- the open session --------------------------------------------------------------------

    @property
    def current(self) -> OpenSession | None:
        """The open session's handle (its lock and file); None on the home screen."""
        return self.workspace.current

    @property
    def session(self) -> Session | None:
        """The open session (None on the home screen)."""
        return self.workspace.session

    def open_session(self, reference: str | Path) -> None:
        """Lock and load a session and go where it stands; errors are shown, not raised."""
        from engine.session import SessionError

        self.close_session()
        try:
            self.workspace.open(reference)
        except SessionError as error:
            self.show_error("This session cannot be opened", str(error))
            return
        self.show_phase()

    def create_session(self, name: str, **fields: Any) -> None:
        """Create, lock and save a new session, then start its first demonstration."""
        from engine.session import SessionError

        self.close_session()
        try:
            self.workspace.create(name, **fields)
        except (SessionError, ValueError) as error:
            self.show_error("The session could not be created", str(error))
            return
        self.show_phase()

    def open_example(self, path: Path) -> None:
        """Copy an example session into the sessions folder (a fresh id) and open the copy."""
        from engine.session import SessionError

        try:
            target = self.workspace.copy_example(path)
        except (SessionError, OSError) as error:
            self.show_error("The example cannot be opened", str(error))
            return
        self.open_session(target.stem)

    def enter_session(self, current: OpenSession) -> None:
        """Make `current` (opened and locked elsewhere: a study's door) the open session and
        go where it stands."""
        self.close_session()
        self.workspace.adopt(current)
        self.show_phase()

    @property
    def log_folder(self) -> Path:
        """The folder the error log is kept under (its `.logs`): the sessions folder, or a
        study's own folder in its door."""
        return self.door.log_folder if self.door is not None else self.store.folder

    def replace_session(self, session: Session) -> None:
        """Make `session` the open one without saving it (the next save writes it)."""
        self.workspace.replace(session)

    def close_session(self) -> None:
        """Release the open session's lock; a running round is no longer listened to first."""
        self.rounds.close()
        self.workspace.close()

    @on(SessionEdit)
    async def apply_session_edit(self, edit: SessionEdit) -> None:
        """A screen posted what the user did: change the session and save it (the one
        writer), then tell the screen. One edit at a time: the keys after it wait."""
        await self.writer.apply(edit)

    # -- the round ---------------------------------------------------------------------------

    @property
    def round_running(self) -> bool:
        """True while the round pipeline runs in its worker."""
        return self.rounds.running

    @property
    def latest_progress(self) -> tuple[RoundProgress, tuple[float, ...]] | None:
        """The round's last progress event and its losses so far (None before the first)."""
        return self.rounds.latest_progress

    def start_round(self) -> None:
        """Train the current round in the App's worker (it outlives the training screen)."""
        from engine.session import session_status

        current = self.current
        if current is None or self.round_running:
            return
        index = session_status(current.session).round
        self.rounds.start(current, index, self.round_runner, self.explainer_settings)

    def cancel_round(self) -> None:
        """Ask the worker to stop at its next check (every finished stage is saved)."""
        self.rounds.cancel()

    async def stop_round(self) -> None:
        """Stop the round's thread (bounded) and save the newest session it produced."""
        newest = await self.rounds.stop()
        if newest is not None and newest is not self.session and self.current is not None:
            self.replace_session(newest)  # its message may still be queued: saved by the quit

    def on_round_progressed(self, message: messages.RoundProgressed) -> None:
        """Keep the latest progress and show it on the training screen."""
        self.rounds.progressed(message)

    async def on_round_advanced(self, message: messages.RoundAdvanced) -> None:
        """A stage finished: save its session and make it the open one (the one writer)."""
        await self.rounds.advanced(message)

    def on_round_finished(self, message: messages.RoundFinished) -> None:
        """Every stage is saved: show the results."""
        self.rounds.finished(message)

    def on_round_cancelled(self, message: messages.RoundCancelled) -> None:
        """Tell the training screen; everything finished so far is saved."""
        self.rounds.cancelled(message)

    def on_round_failed(self, message: messages.RoundFailed) -> None:
        """Explain the failure in plain words; the traceback goes to the log."""
        self.rounds.failed(message)

    # -- actions -----------------------------------------------------------------------------

    def action_quit(self) -> None:
        """Save and quit (q and ctrl+q); if the save fails, ask before quitting without it.

        Queued behind the App's messages: an edit a key just posted (the interview's last
        Enter, then ctrl+q at once) is saved first, and the quit never saves over it.
        """
        self.call_later(self.exits.quit)

    def action_interrupt(self) -> None:
        """ctrl+c: ask whether to cancel the running work; otherwise do nothing."""
        self.exits.interrupt()

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        """Below 80 columns the Contrast key leaves the footer (it still works)."""
        if action == "toggle_contrast":
            return self._size_class != "small"
        if action == "contrast_off_footer":
            return self._size_class == "small"
        return True

    def action_contrast_off_footer(self) -> None:
        """F2 where the footer has no room for it: the same switch."""
        self.action_toggle_contrast()

    def action_help(self) -> None:
        """List every key of the current screen and the global ones."""
        from wumpus_tui.screens.help import HelpScreen

        if not isinstance(self.screen, HelpScreen):
            self.push_screen(HelpScreen(self.screen))

    def action_toggle_contrast(self) -> None:
        """Switch the high-contrast theme on or off, and remember the choice."""
        self.theme = DEFAULT_THEME if self.theme == HIGH_CONTRAST_THEME else HIGH_CONTRAST_THEME
        self.ui_settings.theme = self.theme
        self.ui_settings.save(self.settings_path)
        state = "on" if self.theme == HIGH_CONTRAST_THEME else "off"
        self.notify(f"High contrast {state} (F2 switches it back).", timeout=3)
