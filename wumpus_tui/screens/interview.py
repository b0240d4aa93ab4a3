"""`InterviewScreen`: the paper's six closing questions; the answers are saved in the session.

Answers typed but not yet saved are taken in by a quit or SIGHUP (`typed_interview`) as
an interview without `completed_at`, so the session resumes here with them filled in. The
last step is explicit: Enter on the last question goes to "Save answers", and only that
button (Enter on it, a click, or ctrl+s) saves and says "Saved, thank you".
"""

from __future__ import annotations

from typing import ClassVar

from textual import events
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import VerticalScroll
from textual.widgets import Button, Footer, Static

from engine.session import INTERVIEW_QUESTIONS, Interview, Session
from wumpus_tui.screens.base import WumpusScreen
from wumpus_tui.session_edits import InterviewAnswered
from wumpus_tui.widgets.answer_field import AnswerField
from wumpus_tui.widgets.field_label import GUTTER, MARKER, FieldLabel, mark_focused

SAVE_LABEL = "Save answers"
SAVE_HINT = " (Enter)"
"""The last step's button, and what it says while it has the focus."""


class InterviewScreen(WumpusScreen[None]):
    """A wrapping field per answer; Enter goes to the next question, after the last one to
    "Save answers"."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("ctrl+s", "save_answers", "Save answers"),
        # q types a letter here, so the footer shows the other way out (the App's quit).
        Binding("ctrl+q", "app.quit", "Save & quit", key_display="^q", priority=True),
        Binding("tab", "app.focus_next", "Next question", show=False),
        # A priority binding runs while the App handles the Enter key, before it routes the
        # keys typed after it (fast typing, a laggy SSH link): they go to the next field. It
        # also keeps Enter from breaking an answer into lines.
        Binding("enter", "next_question", "Next question", show=False, priority=True),
    ]

    def __init__(self) -> None:
        super().__init__()
        self.submitting = False
        """The answers were handed to the App and are being saved: another Enter does nothing."""

    def compose(self) -> ComposeResult:
        """The questions, each with its answer field."""
        yield Static("A few closing questions", classes="heading")
        with VerticalScroll(id="interview"):
            yield Static(
                "Answer in your own words (any answer may be left empty). Enter moves to the "
                "next question, and after the last one to Save answers; F1 shows the keys.",
                classes="hint",
            )
            for number, (key, question) in enumerate(INTERVIEW_QUESTIONS, start=1):
                yield FieldLabel(f"{number}. {question}", f"answer-{key}", classes="question")
                # The cursor stays at the end: typing after a resume adds to an answer.
                yield AnswerField(id=f"answer-{key}", placeholder="your answer")
            yield Button(GUTTER + SAVE_LABEL, id="save-answers", compact=True)
        yield Footer(compact=True)

    def on_mount(self) -> None:
        """Fill in answers saved by an earlier quit; start in the first answer field."""
        interview = self.wumpus.session.interview if self.wumpus.session is not None else None
        if interview is not None:
            for key, value in interview.answers.items():
                self.query_one(f"#answer-{key}", AnswerField).value = value
        self.query(AnswerField).first().focus()

    def on_descendant_focus(self, event: events.DescendantFocus) -> None:
        """Put the `›` before the question whose answer has the focus (or the button)."""
        mark_focused(self, self.focused)
        save = self.query_one("#save-answers", Button)
        on_save = self.focused is save
        save.label = f"{MARKER if on_save else GUTTER}{SAVE_LABEL}{SAVE_HINT if on_save else ''}"

    def answers(self) -> dict[str, str]:
        """The non-empty answers typed so far, by question key."""
        answers = {}
        for key, _ in INTERVIEW_QUESTIONS:
            value = self.query_one(f"#answer-{key}", AnswerField).value.strip()
            if value:
                answers[key] = value
        return answers

    def typed_interview(self, session: Session) -> Interview | None:
        """The typed answers as an unfinished interview, for the App to take in before a
        quit's save; None once the interview is finished or when nothing was typed."""
        if not self.is_mounted:
            return None
        if session.interview is not None and session.interview.completed_at is not None:
            return None
        answers = self.answers()
        if not answers and session.interview is None:
            return None
        return Interview(answers=answers, completed_at=None)

    def action_next_question(self) -> None:
        """Next question at once (focus moves before the next key is routed); after the last
        one, to "Save answers"; on that button, save."""
        keys = [key for key, _ in INTERVIEW_QUESTIONS]
        focused = self.focused
        save = self.query_one("#save-answers", Button)
        if focused is save:
            self.action_save_answers()
            return
        current = (focused.id or "").removeprefix("answer-") if focused is not None else ""
        if not isinstance(focused, AnswerField) or current not in keys:
            # Not in an answer (the list itself has the focus): Enter must never finish
            # the interview from here; it goes back into the first answer.
            self.set_focus(self.query_one(f"#answer-{keys[0]}", AnswerField))
            return
        index = keys.index(current)
        if index + 1 < len(keys):
            self.set_focus(self.query_one(f"#answer-{keys[index + 1]}", AnswerField))
        else:
            self.set_focus(save)  # the last step is the person's: saving is not implied

    def on_button_pressed(self, event: Button.Pressed) -> None:
        """A click on "Save answers"."""
        event.stop()
        self.action_save_answers()

    def action_save_answers(self) -> None:
        """Store the answers in the session, save, and show the final results."""
        if self.submitting:
            return  # a second Enter (or ctrl+s) while the first is being saved
        self.submitting = True
        app = self.wumpus
        interview = Interview(answers=self.answers(), completed_at=app.clock())
        app.post_message(InterviewAnswered(self, interview, then=self._answers_saved))

    def _answers_saved(self, error: str | None) -> None:
        """Saved: the final results and a thank-you; a failure stays here, answers kept."""
        self.submitting = False
        if error is not None:
            return  # the error is shown
        app = self.wumpus
        app.show_phase()
        # A message that stays until read (issue 13): a toast may go by unseen, and the
        # person could not tell whether the answers were kept.
        from wumpus_tui.screens.notice import NoticeScreen

        app.push_screen(
            NoticeScreen(
                "Saved, thank you",
                "Your answers are saved with the session. Thank you for teaching the agent.",
            )
        )
