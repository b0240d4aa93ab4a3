"""`StudyCodeScreen`: a study participant types the code they were given (the door's first
screen, and the bottom of its stack: there is no home screen below it).

The code is typed into a password field (never echoed in clear: someone may be watching
over the shoulder). Checking it costs one scrypt per participant and takes the study's
lock, so it runs in a thread worker and posts `CodeChecked`: a key press never waits for
it. A wrong code reads the same whether or not the participant exists (the study's words),
and the wait the study imposes after repeated failures (shared by every door and process)
is shown, counted down, and enforced here too: Enter does nothing until it has passed.
"""

from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING, ClassVar

from textual import on, work
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Vertical
from textual.timer import Timer
from textual.widgets import Footer, Input, Static

from wumpus_tui.messages import CodeChecked, ParticipantEntered
from wumpus_tui.plain import plain_line
from wumpus_tui.screens.base import WumpusScreen

if TYPE_CHECKING:
    from engine.study import Participant
    from wumpus_tui.study_door import StudyDoor

CODE_FIELD_CHARS = 40
"""The longest text the field takes (a code is 8 characters, with room for spaces)."""

ASK = (
    "Please type the code you were given (8 letters and digits, for example ABCD-EFGH). "
    "Capital or small letters, spaces and dashes do not matter. Then press Enter."
)
CHECKING = "Checking your code…"


def wait_words(seconds: float) -> str:
    """'Please wait 8 seconds before trying again.' (whole seconds, rounded up)."""
    whole = max(1, math.ceil(seconds))
    return f"Please wait {whole} second{'s' if whole != 1 else ''} before trying again."


class StudyCodeScreen(WumpusScreen[None]):
    """The code field; Enter checks the code (in a thread), then consent or the session."""

    BINDINGS: ClassVar[list[BindingType]] = [
        # q types a letter here: the footer shows the other way out (the App's quit).
        Binding("ctrl+q", "app.quit", "Quit", key_display="^q", priority=True),
    ]

    def __init__(self) -> None:
        super().__init__()
        self.checking = False
        """A code is being checked: another Enter does nothing until the answer."""
        self.wait_until = 0.0
        """`time.monotonic()` before which no code is checked (the study's shared wait)."""
        self._countdown: Timer | None = None

    @property
    def door(self) -> StudyDoor:
        """The study's door (this screen exists only in door mode)."""
        door = self.wumpus.door
        if door is None:
            raise RuntimeError("the code screen belongs to a study's door")
        return door

    def compose(self) -> ComposeResult:
        """The study's title (the researcher's text, shown as text), the question, the field."""
        with Vertical(id="study-code"):
            yield Static(plain_line(self.door.study.settings.title), classes="title")
            yield Static(ASK, classes="intro", id="code-ask")
            yield Input(
                id="code",
                password=True,
                max_length=CODE_FIELD_CHARS,
                placeholder="your code",
            )
            yield Static("", id="code-message", markup=False)
        yield Footer(compact=True)

    def on_mount(self) -> None:
        """Start in the field."""
        self.query_one("#code", Input).focus()

    def say(self, text: str) -> None:
        """Show `text` under the field (plain words, never markup)."""
        self.query_one("#code-message", Static).update(text)

    @property
    def waiting(self) -> float:
        """Seconds left of the study's wait (0 when a code may be tried)."""
        return max(0.0, self.wait_until - time.monotonic())

    @on(Input.Submitted, "#code")
    def submitted(self, event: Input.Submitted) -> None:
        """Enter: check the code in a thread, unless one is being checked or a wait runs."""
        event.stop()
        if self.checking:
            return
        if self.waiting > 0:
            self.say(wait_words(self.waiting))
            return
        typed = event.value
        if not typed.strip():
            self.say("Please type your code first.")
            return
        self.checking = True
        self.say(CHECKING)
        self._check(typed)

    @work(thread=True, exclusive=True, exit_on_error=False, group="study-code")
    def _check(self, typed: str) -> None:
        """The study's check, off the event loop; its answer comes back as a message."""
        from wumpus_tui.study_entry import check_code

        self.post_message(check_code(self.door, typed))

    def on_code_checked(self, message: CodeChecked) -> None:
        """The study answered: wait, try again, or go on to the consent or the session."""
        self.checking = False
        field = self.query_one("#code", Input)
        check = message.check
        if check is None:
            self.say(message.trouble or "")
            return
        if check.wait_seconds > 0:
            self.start_wait(check.wait_seconds)
            return
        field.value = ""
        if check.participant is None:
            self.say(check.message)
            return
        if self.door.came_in(self.wumpus, check.participant):
            self.checking = True  # the session is being opened: Enter waits for it
            self.say("Opening your session…")
            self._enter(check.participant)
        else:
            self.say("")

    @work(thread=True, exclusive=True, exit_on_error=False, group="study-enter")
    def _enter(self, participant: Participant) -> None:
        """Open the participant's session (consent given at an earlier join), off the loop."""
        from wumpus_tui.study_entry import enter_study

        self.post_message(enter_study(self.door, participant, None))

    def on_participant_entered(self, message: ParticipantEntered) -> None:
        """The session is open: where they stopped (or why it cannot be opened)."""
        self.checking = False
        self.door.entered(self.wumpus, message)

    def start_wait(self, seconds: float) -> None:
        """Refuse codes for `seconds`, counting down under the field."""
        self.wait_until = time.monotonic() + seconds
        self.say(wait_words(seconds))
        if self._countdown is not None:
            self._countdown.stop()
        self._countdown = self.set_interval(1.0, self._tick)

    def _tick(self) -> None:
        """One second of the wait has passed: say how long is left, or that it is over."""
        left = self.waiting
        if left > 0:
            self.say(wait_words(left))
            return
        if self._countdown is not None:
            self._countdown.stop()
            self._countdown = None
        self.say("You can try your code again now.")
