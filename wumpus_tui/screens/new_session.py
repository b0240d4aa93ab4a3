"""`NewSessionScreen`: name, world and explainer; Enter accepts the defaults and starts playing."""

from __future__ import annotations

from typing import ClassVar

from textual import events
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Vertical
from textual.widgets import Footer, Input, RadioSet, Static

from engine.session import WorldSettings
from engine.session.ids import SESSION_NAME_CHARS
from wumpus_tui.screens.base import WumpusScreen
from wumpus_tui.widgets.choice_button import ChoiceButton
from wumpus_tui.widgets.field_label import FieldLabel, mark_focused

WORLDS = (
    ("Deterministic: every move goes where you press", 0.0),
    ("Slippery (slip 0.1): one move in ten may go another way", 0.1),
    ("Very slippery (slip 0.2): one move in five may go another way", 0.2),
)
EXPLAINERS = (
    ("Offline (built in; nothing leaves this computer)", "offline"),
    ("Gemini (sends the round's numbers to Google)", "gemini"),
    ("OpenAI-compatible server (e.g. a local Ollama)", "openai"),
)
DEFAULT_NAME = "My session"


class NewSessionScreen(WumpusScreen[None]):
    """The form; Escape goes back (nothing has been created yet)."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("enter", "accept", "Start", key_display="⏎", priority=True),
        Binding("escape", "back", "Back", key_display="esc"),
    ]

    def compose(self) -> ComposeResult:
        """Name, world, explainer, and a line saying that Enter starts."""
        settings = self.wumpus.explainer_settings
        chosen = settings.explainer if settings is not None else "offline"
        with Vertical(id="new-session"):
            yield Static("New session", classes="title")
            yield FieldLabel("Name (optional)", "name", classes="section")
            yield Input(value="", placeholder=DEFAULT_NAME, id="name")
            yield FieldLabel(
                "World  (Tab to move here, arrows and Space to choose)", "world", classes="section"
            )
            with RadioSet(id="world"):
                for index, (label, _) in enumerate(WORLDS):
                    yield ChoiceButton(label, value=index == 0)
            yield FieldLabel("Explainer", "explainer", classes="section")
            with RadioSet(id="explainer"):
                for label, name in EXPLAINERS:
                    yield ChoiceButton(label, value=name == chosen)
            yield Static(
                "Press Enter to start your first demonstration (F1: the keys).", classes="hint"
            )
        yield Footer(compact=True)

    def on_input_changed(self, event: Input.Changed) -> None:
        """A name longer than a session keeps is cut here, and the form says so (a paste of
        a megabyte was cut silently when the session was made)."""
        if event.input.id != "name" or len(event.value) <= SESSION_NAME_CHARS:
            return
        event.input.value = event.value[:SESSION_NAME_CHARS]
        if not self.query("#name-cut"):
            note = (
                f"Names keep their first {SESSION_NAME_CHARS} characters: the rest of what "
                "was typed or pasted was left out."
            )
            self.query_one("#new-session", Vertical).mount(
                Static(note, id="name-cut", classes="hint"), after=event.input
            )

    def on_descendant_focus(self, event: events.DescendantFocus) -> None:
        """Put the `›` on the label of the field that now has the focus."""
        mark_focused(self, self.focused)

    def action_accept(self) -> None:
        """Create the session with what is chosen and go to demonstration 1."""
        name = self.query_one("#name", Input).value.strip() or DEFAULT_NAME
        world_index = self.query_one("#world", RadioSet).pressed_index
        explainer_index = self.query_one("#explainer", RadioSet).pressed_index
        slip = WORLDS[max(world_index, 0)][1]
        explainer = EXPLAINERS[max(explainer_index, 0)][1]
        self.wumpus.create_session(name, world=WorldSettings(slip=slip), explainer=explainer)

    def action_back(self) -> None:
        """Back to the home screen."""
        self.wumpus.pop_screen()
