"""`HomeScreen`: start a new session, resume one (with where it stands), or open an example."""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import TYPE_CHECKING, ClassVar

from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Vertical
from textual.widgets import Footer, OptionList, Static
from textual.widgets.option_list import Option

from wumpus_tui.plain import plain_line
from wumpus_tui.screens.base import WumpusScreen
from wumpus_tui.widgets.marked_list import MarkedOptionList

if TYPE_CHECKING:
    from engine.session import SessionEntry

INTRO = (
    "Teach an agent to reach the goal on a grid with holes and a monster, by showing it how. "
    "You play 15 games; the agent learns from them and tells you, in plain words, how to "
    "teach it better."
)


def entry_prompt(entry: SessionEntry, duplicated: bool = False) -> str:
    """One line per session file: its name and where it stands (or why it cannot be read).

    When another file holds the same session id (a backup copy), the line names its file so
    the two read apart (issue 12).
    """
    if not entry.ok or entry.status is None:
        return f"{entry.name} — cannot be read: {entry.error}"
    line = f"{entry.name} — {entry.status.describe()}"
    if duplicated:
        line += f" (file {entry.path.name}; another file holds the same session)"
    return line


def option_id(entry: SessionEntry, duplicated: bool = False) -> str:
    """The list option's id: `s:<session id>` for a session in its own `<id>.json`,
    `p:<path>` for one in another file or sharing its id with another file (issue 12: two
    files with one id crashed every start with DuplicateID), `bad:<file name>` for an
    unreadable file (option ids must be unique however many such files there are).
    """
    if not entry.ok or not entry.id:
        return f"bad:{entry.path.name}"
    if duplicated or entry.path.stem != entry.id:
        return f"p:{entry.path}"
    return f"s:{entry.id}"


def duplicated_ids(entries: list[SessionEntry]) -> set[str]:
    """Session ids held by more than one file of the listing."""
    counts = Counter(entry.id for entry in entries if entry.ok and entry.id)
    return {session_id for session_id, count in counts.items() if count > 1}


class HomeScreen(WumpusScreen[None]):
    """The first screen: n for a new session, Enter on a session to resume it."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("n", "new_session", "New session"),
        Binding("enter", "open", "Open", show=True, key_display="⏎"),
        Binding("e", "focus_examples", "Examples"),
    ]

    def compose(self) -> ComposeResult:
        """Title, intro, the session list and the examples list."""
        with Vertical(id="home"):
            yield Static("Wumpus TUI", classes="title")
            yield Static(INTRO, classes="intro")
            yield Static("Your sessions  (n: start a new one)", classes="section")
            # A `›` marks the chosen session without colour (NO_COLOR, plain text; issue 13).
            yield MarkedOptionList(id="sessions")
            yield Static("Examples  (e; each opens as your own copy)", classes="section")
            yield MarkedOptionList(id="examples")
        yield Footer(compact=True)

    def on_screen_resume(self) -> None:
        """Refresh when coming back from a session (its status has changed).

        The first fill waits for the App's first frame (`App.on_ready`): reading the session
        files needs the engine's models, which the first frame must not wait for.
        """
        if self.wumpus.first_frame_shown:
            self.refresh_entries()

    def refresh_entries(self) -> None:
        """Read the sessions folder and the examples folder again."""
        sessions = self.query_one("#sessions", OptionList)
        sessions.clear_options()
        entries, problem = self._listing()
        if entries:
            twice = duplicated_ids(entries)
            sessions.add_options(
                Option(
                    plain_line(entry_prompt(e, e.id in twice)),
                    id=option_id(e, e.id in twice),
                    disabled=not e.ok,
                )
                for e in entries
            )
        elif problem is not None:
            sessions.add_option(Option(plain_line(problem), disabled=True))
        else:
            sessions.add_option(Option("No sessions yet — press n to start one", disabled=True))
        examples = self.query_one("#examples", OptionList)
        examples.clear_options()
        example_entries = [e for e in self.example_entries() if e.ok]
        if example_entries:
            examples.add_options(
                Option(plain_line(f"{e.name} — {e.status.describe()}"), id=f"x:{e.path}")
                for e in example_entries
            )
        else:
            examples.add_option(Option("No examples in this installation", disabled=True))
        readable = [i for i, entry in enumerate(entries) if entry.ok]
        sessions.highlighted = readable[0] if readable else None  # Enter resumes the newest
        examples.highlighted = 0 if example_entries else None

    def _listing(self) -> tuple[list[SessionEntry], str | None]:
        """The sessions folder's entries, or none and why the folder cannot be listed.

        Why (issue 12): a folder name the system refuses (5000 characters) raised from
        `is_dir()` and crashed the home screen; it is now one plain line in the list.
        """
        from engine.session import SessionError

        try:
            store = self.wumpus.store
            return (store.list() if store.folder.is_dir() else []), None
        except (SessionError, OSError, ValueError) as error:
            reason = error.strerror if isinstance(error, OSError) and error.strerror else error
            return [], f"The sessions folder cannot be read: {reason}"

    def example_entries(self) -> list[SessionEntry]:
        """The example sessions shipped in the repository's `sessions/` folder."""
        folder = self.wumpus.examples_dir
        if folder is None or not folder.is_dir():
            return []
        from engine.session import SessionStore

        entries = SessionStore(folder).list()
        return sorted(entries, key=lambda e: e.name)

    def on_option_list_option_selected(self, event: OptionList.OptionSelected) -> None:
        """Enter on a session resumes it; on an example opens a copy."""
        event.stop()
        self._open_option(event.option.id)

    def _open_option(self, option_id: str | None) -> None:
        if not option_id:
            return
        kind, _, value = option_id.partition(":")
        if kind == "s":
            self.wumpus.open_session(value)
        elif kind == "p":
            self.wumpus.open_session(Path(value))
        elif kind == "x":
            self.wumpus.open_example(Path(value))

    def action_open(self) -> None:
        """Open the highlighted entry of the focused list."""
        focused = self.focused
        if isinstance(focused, OptionList) and focused.highlighted is not None:
            option = focused.get_option_at_index(focused.highlighted)
            if not option.disabled:
                self._open_option(option.id)

    def action_new_session(self) -> None:
        """The new-session form."""
        from wumpus_tui.screens.new_session import NewSessionScreen

        self.app.push_screen(NewSessionScreen())

    def action_focus_examples(self) -> None:
        """Move to the examples list."""
        self.query_one("#examples", OptionList).focus()
