"""The Textual app: the factory tests use, the App that owns the session and the round worker.

The App holds what must outlive a screen (the open session, its lock, the training worker)
and decides which screen the session's status calls for, so a resume lands where the user
left. Screens only show things and report what the user did.
"""

from __future__ import annotations

import asyncio
import contextlib
import dataclasses
import signal
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar

from textual import events
from textual.app import App
from textual.binding import Binding, BindingType
from textual.screen import Screen

from wumpus_tui.app_options import (  # EXAMPLES_DIR: re-exported, scripts import it here
    EXAMPLES_DIR,  # noqa: F401
    AppOptions,
    default_settings_path,
    now_iso,
    size_class,
)
from wumpus_tui.messages import ProgressInfo
from wumpus_tui.round_work import RoundWork
from wumpus_tui.theme import (
    DEFAULT_THEME,
    HIGH_CONTRAST,
    HIGH_CONTRAST_THEME,
    UISettings,
)

if TYPE_CHECKING:
    from engine.demonstrations import Demonstration
    from engine.session import OpenSession, Session, SessionStore
    from wumpus_tui.pipeline import RoundRunner

# engine modules are imported inside the methods that use them, after the first frame
# (DESIGN §2: the first frame must not wait for pydantic models, gymnasium or torch).

MIN_WIDTH, MIN_HEIGHT = 60, 20
"""Below this the layout cannot be read; 80x24 is the size it is designed for."""


class WumpusApp(RoundWork, App[int]):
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

    def __init__(
        self, sessions_dir: Path | None, options: AppOptions | None = None, **fields: Any
    ) -> None:
        """`options` (or the same names as keywords, see `AppOptions`) set what tests inject."""
        super().__init__()
        options = dataclasses.replace(options or AppOptions(), **fields)
        self.options = options
        self.sessions_dir = sessions_dir
        self._store: SessionStore | None = options.store
        self.explainer_settings = options.explainer_settings
        self.seed = options.seed
        self.clock = options.clock or now_iso
        self._round_runner = options.round_runner
        self.examples_dir = options.examples_dir
        self.settings_path = options.settings_path
        self.replay_autoplay = options.replay_autoplay
        self.ui_settings = UISettings.load(options.settings_path)
        self.first_frame_shown = False
        self.current: OpenSession | None = None
        self.latest_progress: tuple[ProgressInfo, tuple[float, ...]] | None = None
        self._quitting = False
        self._size_class = "normal"
        self._asking_to_quit = False
        self.farewell: str | None = None
        """Printed by `run_app` after a quit that saved: where the session stands."""

    @property
    def store(self) -> SessionStore:
        """The sessions folder (built on first use, after the first frame)."""
        if self._store is None:
            from engine.session import SessionStore

            self._store = SessionStore(self.sessions_dir)
        return self._store

    @property
    def round_runner(self) -> RoundRunner:
        """The round pipeline (the engine's unless a test injected one)."""
        if self._round_runner is None:
            from wumpus_tui.pipeline import default_round_runner

            self._round_runner = default_round_runner
        return self._round_runner

    # -- start-up ----------------------------------------------------------------------------

    def get_default_screen(self) -> Screen:
        """The home screen is the bottom of the stack: every "back to home" pops to it."""
        from wumpus_tui.screens.home import HomeScreen

        return HomeScreen()

    def on_mount(self) -> None:
        """Register the high-contrast theme, apply the remembered one, open `--session`."""
        self.register_theme(HIGH_CONTRAST)
        self.theme = self.ui_settings.theme
        if self.options.handle_signals:
            with contextlib.suppress(NotImplementedError, RuntimeError, ValueError):
                asyncio.get_running_loop().add_signal_handler(signal.SIGHUP, self._on_hangup)
        if self.options.session is not None:
            self.open_session(self.options.session)
        self.check_size(self.size.width, self.size.height)

    def on_ready(self, event: events.Ready) -> None:
        """The first frame is up: tell a test or benchmark, fill the home lists, warm up."""
        self.first_frame_shown = True
        if self.options.on_ready is not None:
            self.options.on_ready(self)
        refresh = getattr(self.screen_stack[0], "refresh_entries", None)
        if refresh is not None:
            refresh()
        if self.options.warm_up:
            self.warm_up()

    def on_unmount(self) -> None:
        """Remove the SIGHUP handler (the loop outlives the app in tests)."""
        if self.options.handle_signals:
            with contextlib.suppress(Exception):
                asyncio.get_running_loop().remove_signal_handler(signal.SIGHUP)

    # -- size --------------------------------------------------------------------------------

    def on_resize(self, event: events.Resize) -> None:
        """Show or hide the "window too small" notice."""
        self.check_size(event.size.width, event.size.height)

    def check_size(self, width: int, height: int) -> None:
        """Cover everything with a clear message while the terminal is below the minimum;
        mark the App `-small` (below 80x24) or `-large` (from 110x36) for the stylesheet."""
        from wumpus_tui.screens.too_small import TooSmallScreen

        size = size_class(width, height)
        if self._size_class != size:
            self._size_class = size
            self.set_class(size == "small", "-small")
            self.set_class(size == "large", "-large")
            self.refresh_bindings()
            for grid in self.query("WorldGrid"):
                grid.refresh(layout=True)

        small = width < MIN_WIDTH or height < MIN_HEIGHT
        on_top = isinstance(self.screen, TooSmallScreen)
        if small and not on_top:
            self.push_screen(TooSmallScreen(MIN_WIDTH, MIN_HEIGHT))
        elif small and on_top:
            self.screen.show_size(width, height)
        elif not small and on_top:
            self.pop_screen()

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
        """Close the session and return to the home screen."""
        self.close_session()
        while len(self.screen_stack) > 1:
            self.pop_screen()
        refresh = getattr(self.screen, "refresh_entries", None)
        if refresh is not None:
            refresh()

    def show_error(self, title: str, message: str, details: str = "") -> None:
        """A friendly error dialog; closing it changes nothing."""
        from wumpus_tui.screens.error import ErrorScreen

        self.push_screen(ErrorScreen(title, message, details))

    def show_phase(self) -> None:
        """Show the screen the open session's status calls for (the resume rule)."""
        from wumpus_tui.screens import for_status

        if self.current is None:
            self.go_home()
            return
        session = self.current.session
        from engine.session import session_status

        status = session_status(session)
        if status.phase == "training" and not self.round_running:
            self.goto(for_status(session, status))
            self.start_round()
            return
        self.goto(for_status(session, status))

    # -- sessions ----------------------------------------------------------------------------

    @property
    def session(self) -> Any:
        """The open session (None on the home screen)."""
        return self.current.session if self.current is not None else None

    def open_session(self, reference: str | Path) -> None:
        """Lock and load a session and go where it stands; errors are shown, not raised."""
        from engine.session import SessionError

        self.close_session()
        try:
            self.current = self.store.open(reference)
        except SessionError as error:
            self.show_error("This session cannot be opened", str(error))
            return
        self.show_phase()

    def create_session(self, name: str, **fields: Any) -> None:
        """Create, lock and save a new session, then start its first demonstration."""
        from engine.session import SessionError

        self.close_session()
        try:
            self.current = self.store.create(name, **fields)
            self.current.save(self.current.session.changed(created_at=self.clock()))
        except (SessionError, ValueError) as error:
            self.show_error("The session could not be created", str(error))
            return
        self.show_phase()

    def open_example(self, path: Path) -> None:
        """Copy an example session into the sessions folder (a fresh id) and open the copy."""
        from engine.session import SessionError, SessionStore, make_session_id

        try:
            # A store of its own: loading through ours would make it save back to the example.
            example = SessionStore(path.parent).load(path)
            name = self._copy_name(example.name)
            copy = example.model_copy(update={"id": make_session_id(name), "name": name})
            target = self.store.save(copy, path=self.store.path_for(copy.id))
        except (SessionError, OSError) as error:
            self.show_error("The example cannot be opened", str(error))
            return
        self.open_session(target.stem)

    def _copy_name(self, name: str) -> str:
        """`name (copy N)`: each copy of an example reads apart in the list of sessions."""
        taken = {entry.name for entry in self.store.list() if entry.ok}
        number = 1
        while f"{name} (copy {number})" in taken:
            number += 1
        return f"{name} (copy {number})"

    def try_save(self) -> str | None:
        """Save the open session; the failure in words, or None once it is on disk."""
        if self.current is None:
            return None
        from engine.session import SessionError

        try:
            self.current.save()
        except (SessionError, OSError) as error:
            return str(error)
        return None

    def save(self) -> bool:
        """Save the open session; a failure is shown and reported as False."""
        error = self.try_save()
        if error is not None:
            self.show_error("Your work could not be saved", error)
        return error is None

    def commit(self, session: Session) -> bool:
        """Save `session` as the open one's new state; a failure is shown, the old one kept."""
        from engine.session import SessionError

        if self.current is None:
            return False
        try:
            self.current.save(session)
        except (SessionError, OSError) as error:
            self.show_error("Your work could not be saved", str(error))
            return False
        return True

    def close_session(self) -> None:
        """Release the open session's lock; a round worker's later saves are refused first."""
        if self.current is not None:
            self.refuse_round_saves()
            self.current.close()
            self.current = None

    def record_demonstration(self, demonstration: Demonstration) -> None:
        """Append a finished episode to the session and save at once (held even if the save
        fails: the game is not lost, and the next save or the quit writes it)."""
        self.current.session = self.current.session.with_demonstration(demonstration)
        self.save()

    def update_round(self, index: int, **fields: Any) -> None:
        """Set fields of a round record (rating, choice, stages) and save (held even if the
        save fails, like a demonstration)."""
        self.current.session = self.current.session.with_round_changes(index, **fields)
        self.save()

    # -- actions -----------------------------------------------------------------------------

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

    @property
    def size_class(self) -> str:
        """'small' (below 80x24), 'normal' or 'large' (from 110x36): layouts follow it."""
        return self._size_class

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


def make_app(
    sessions_dir: Path | str | None,
    explainer_settings: Any = None,
    seed: int = 0,
    clock: Callable[[], str] | None = None,
    **options: Any,
) -> WumpusApp:
    """Build the app with its sessions folder, explainer, seed and clock (tests inject fakes).

    `options` are the other fields of `AppOptions`. The settings file defaults to a hidden
    file in the sessions folder (so a test's temporary folder isolates it too), or the user
    config dir when no folder is given. `warm_up` imports the training stack in a thread once
    the first frame is up, so that the one-off cost of loading torch (its libraries hold the
    GIL for ~0.4 s) is paid on the home screen, not while a round trains.
    """
    folder = Path(sessions_dir).expanduser() if sessions_dir is not None else None
    if options.get("settings_path") is None:
        options["settings_path"] = default_settings_path(folder)
    fields = AppOptions(explainer_settings=explainer_settings, seed=seed, clock=clock, **options)
    return WumpusApp(folder, fields)


def run_app(sessions_dir: Path | None, session: str | None, explainer_settings: Any) -> int:
    """Run the TUI until the user quits; the CLI's entry point. Returns the exit code.

    `session` is a `--session ID|PATH` the CLI has already checked; it is opened at once.
    """
    from engine.session import SessionStore

    reference: Path | None = None
    if session is not None:
        reference = SessionStore(sessions_dir).resolve(session)
    app = make_app(sessions_dir, explainer_settings, session=reference, handle_signals=True)
    result = app.run()
    # A crash (an exception the app could not handle) sets return_code 1 and returns None.
    code = app.return_code or int(result or 0)
    if code == 0 and app.farewell:
        import shutil
        import textwrap

        width = max(40, min(shutil.get_terminal_size().columns, 100) - 1)
        print("\n".join(textwrap.fill(line, width) for line in app.farewell.splitlines()))
    return code
