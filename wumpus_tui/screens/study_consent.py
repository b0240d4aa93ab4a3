"""`StudyConsentScreen`: the study's consent text, then Enter to agree or D to decline.

The text is the researcher's `consent.md`, shown as plain markdown: Textual's `Markdown`
reads it as markdown, never as Rich or Textual markup (brackets stay brackets), links are
not followed, and it is drawn within the one bound on markdown from outside
(`BudgetedMarkdown`: by characters and by what it costs to draw; the study has already
removed escapes and control characters). Agreeing or declining is stored by the study under its
lock, in a thread (a concurrent `study add` may hold it); a decline stores only that fact.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar

from textual import work
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import VerticalScroll
from textual.widgets import Footer, Static

from wumpus_tui.messages import ConsentDeclined, ParticipantEntered
from wumpus_tui.screens.base import WumpusScreen
from wumpus_tui.widgets.budgeted_markdown import BudgetedMarkdown

if TYPE_CHECKING:
    from engine.study import Participant
    from wumpus_tui.study_door import StudyDoor

KEYS = "Enter: I agree and want to begin.    D: I do not agree."
"""The two answers, in words (also in the footer)."""


class StudyConsentScreen(WumpusScreen[None]):
    """The consent text; Enter agrees (then the first game), D declines (then goodbye)."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("enter", "agree", "I agree", key_display="⏎"),
        Binding("d", "decline", "I do not agree"),
    ]

    def __init__(self, participant: Participant, text: str) -> None:
        super().__init__()
        self.participant = participant
        self.text = text
        self.answering = False
        """An answer is being stored: a second key does nothing until it is."""

    @property
    def door(self) -> StudyDoor:
        """The study's door (this screen exists only in door mode)."""
        door = self.wumpus.door
        if door is None:
            raise RuntimeError("the consent screen belongs to a study's door")
        return door

    def compose(self) -> ComposeResult:
        """A heading, the consent text (scrollable) and the two keys in words."""
        yield Static("Before you start: please read this", classes="heading")
        with VerticalScroll(id="consent-box"):
            yield BudgetedMarkdown(self.text, id="consent")
        yield Static(KEYS, id="consent-keys", classes="dialog-keys")
        yield Static("", id="consent-message", markup=False)
        yield Footer(compact=True)

    def on_mount(self) -> None:
        """The text has the focus: arrows and PgDn scroll it."""
        self.query_one("#consent-box").focus()

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        """Both answers are offered until one is being stored."""
        if action in ("agree", "decline"):
            return not self.answering
        return True

    def action_agree(self) -> None:
        """Enter: store the consent and open the participant's session."""
        self._answer(True)

    def action_decline(self) -> None:
        """D: store only that the participant declined, then say goodbye."""
        self._answer(False)

    def _answer(self, agreed: bool) -> None:
        if self.answering:
            return
        self.answering = True
        self.refresh_bindings()
        self.query_one("#consent-message", Static).update("One moment…")
        self._store(agreed)

    @work(thread=True, exclusive=True, exit_on_error=False, group="study-consent")
    def _store(self, agreed: bool) -> None:
        """The study stores the answer (and opens the session) off the event loop."""
        from wumpus_tui.study_entry import enter_study

        self.post_message(enter_study(self.door, self.participant, agreed))

    def on_participant_entered(self, message: ParticipantEntered) -> None:
        """The session is open: the first game (or where they stopped)."""
        self.door.entered(self.wumpus, message)

    def on_consent_declined(self, message: ConsentDeclined) -> None:
        """Stored: the goodbye."""
        self.door.declined_consent(self.wumpus, message)
