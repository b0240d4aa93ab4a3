"""`wumpus-tui study join DIR`: the participant's door into a study (DESIGN §15).

The door is a mode of the ordinary App, made by the factory (posting's `make_posting` takes
options, not subclasses): `StudyDoor` is the option. It decides what the App's three
choices are for a participant: the bottom screen (the code, never home), the screen a
session's status calls for (the session's own screens with every way out of the session
taken away, and "done" at the end), and the words printed after quitting. Why one object:
everything a participant may reach follows from these three, so a key walk over the
screens they lead to checks the whole door.

The study itself (codes, consent, the session's creation) is the Textual-free
`engine.study`; the door's screens ask it from threads (`study_entry`: scrypt, the lock).
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from wumpus_tui.study_entry import TROUBLE_TEXT, log_for_researcher

if TYPE_CHECKING:
    from textual.screen import Screen

    from engine.session import Session, SessionStatus
    from engine.study import Participant, Study
    from wumpus_tui.app import WumpusApp
    from wumpus_tui.messages import ConsentDeclined, ParticipantEntered


DONE_TITLE = "You have finished the study"
DONE_TEXT = (
    "Thank you for taking part. Everything you did is saved for the researcher, and there "
    "is nothing more to do. You can close this window now (press q)."
)
"""The done screen's words (the study's last round, or the closing questions, are done)."""

DECLINED_TITLE = "Thank you"
DECLINED_TEXT = (
    "You chose not to take part. Only that choice was stored: no game and no answer. "
    "You can close this window now (press q)."
)
"""What a participant who declined the consent reads."""

TROUBLE_TITLE = "Your session cannot be opened"


@dataclass
class StudyDoor:
    """The participant's door: the study, and who came in once their code was right.

    `participant` is None until the code screen has found it; `declined` once they said no.
    """

    study: Study
    participant: Participant | None = None
    declined: bool = False
    trouble: str | None = field(default=None)
    """Set when the participant's session could not be opened (what they were told)."""

    @property
    def log_folder(self) -> Path:
        """The folder the error log is kept under: the study's, so the researcher finds the
        details in `DIR/.logs/wumpus-tui.log` (the study's one-line `DIR/study.log` says
        what happened; a participant never sees either)."""
        return self.study.folder

    def first_screen(self) -> Screen:
        """The bottom of the participant's stack: the code screen (there is no home)."""
        from wumpus_tui.screens.study_code import StudyCodeScreen

        return StudyCodeScreen()

    def is_done(self, session: Session) -> bool:
        """Nothing is left for the participant (the study's rule: finished, at the study's
        last round or by their own choice, with the closing questions answered)."""
        return self.study.is_done(session)

    def may_correct(self, round_index: int) -> bool:
        """True while a corrective round is left: `max_rounds` of them after round 0."""
        return round_index < self.study.settings.max_rounds

    def screen_for(self, session: Session, status: SessionStatus) -> Screen:
        """The screen `status` calls for, as a participant sees it (the resume rule of
        `screens.for_status`, with the session's screens narrowed and a done screen)."""
        from wumpus_tui.screens import for_status

        if self.is_done(session):
            from wumpus_tui.screens.study_end import StudyEndScreen

            return StudyEndScreen(DONE_TITLE, DONE_TEXT, kind="done")
        if status.phase in ("demonstrating", "correcting"):
            from wumpus_tui.screens.study_session import StudyDemonstrationScreen

            return StudyDemonstrationScreen()
        if status.phase in ("reviewing", "rating"):
            from wumpus_tui.screens.study_session import StudyResultsScreen

            return StudyResultsScreen(status.round)
        return for_status(session, status)  # training, the closing questions

    def came_in(self, app: WumpusApp, participant: Participant) -> bool:
        """The code was right: ask for the consent (unless given before). True when the
        caller opens the session at once (consent given at an earlier join)."""
        self.participant = participant
        if participant.consent == "agreed":
            return True
        from engine.study import StudyError
        from wumpus_tui.screens.study_consent import StudyConsentScreen

        try:
            text = self.study.consent_text()
        except StudyError as error:
            log_for_researcher(self, f"Participant {participant.id}: {error.details}")
            self.show_trouble(app, TROUBLE_TEXT)
            return False
        app.push_screen(StudyConsentScreen(participant, text))
        return False

    def entered(self, app: WumpusApp, message: ParticipantEntered) -> None:
        """The study opened the participant's session (or could not: say so plainly)."""
        if message.current is None:
            self.show_trouble(app, message.trouble or TROUBLE_TEXT)
            return
        app.enter_session(message.current)

    def declined_consent(self, app: WumpusApp, message: ConsentDeclined) -> None:
        """The decline is stored (or could not be): the goodbye."""
        if message.trouble is not None:
            self.show_trouble(app, message.trouble)
            return
        from wumpus_tui.screens.study_end import StudyEndScreen

        self.declined = True
        app.goto(StudyEndScreen(DECLINED_TITLE, DECLINED_TEXT, kind="declined"))

    def show_trouble(self, app: WumpusApp, text: str) -> None:
        """The participant's files cannot be used: plain words, and only a way out."""
        from wumpus_tui.screens.study_end import StudyEndScreen

        self.trouble = text
        app.goto(StudyEndScreen(TROUBLE_TITLE, text, kind="trouble"))

    def farewell(self, session: Session | None, screen: Screen | None) -> str | None:
        """The words printed after quitting: done, declined, or how to come back."""
        from wumpus_tui.screens import PlaysAGame

        if self.declined:
            return "You chose not to take part. Thank you; goodbye."
        if self.trouble is not None:
            return self.trouble
        if session is None:
            return (
                "You have not started yet. To begin, run the same command again and type your code."
            )
        if self.is_done(session):
            return "You have finished the study. Thank you for taking part!"
        in_a_game = isinstance(screen, PlaysAGame) and screen.in_a_game
        unfinished = " The game you had started was not kept." if in_a_game else ""
        return (
            f"Your work is saved.{unfinished}\n"
            "To go on where you stopped, run the same command again and type your code."
        )


def make_door_app(folder: Path, **options: Any) -> WumpusApp:
    """The App as a participant's door into the study in `folder` (raises `StudyError`).

    No settings file (the theme is not remembered: a shared account must not carry one
    person's choice to the next, and nothing touches a path the participant chose), no
    examples, and the sessions store is the study's.
    """
    from engine.study import Study
    from wumpus_tui.factory import make_app

    study = Study.open(folder)
    options.setdefault("examples_dir", None)
    options.setdefault("settings_path", None)
    options.setdefault("explainer_settings", None)
    return make_app(
        study.sessions_dir,
        door=StudyDoor(study),
        store=study.store,
        **options,
    )


def run_join(folder: Path) -> int:
    """Run the participant's door until they quit; the CLI's `study join`. The exit code.

    A folder that holds no study (or a damaged one) is one line on stderr and exit code 1,
    before any screen: the researcher set the door up, and that is whom it tells.
    """
    from engine.study import StudyError

    try:
        app = make_door_app(Path(folder), handle_signals=True)
    except StudyError as error:
        print(f"wumpus-tui: error: {error}", file=sys.stderr)
        return 1
    result = app.run()
    code = app.return_code or int(result or 0)
    if app.farewell:
        import shutil
        import textwrap

        width = max(40, min(shutil.get_terminal_size().columns, 100) - 1)
        print("\n".join(textwrap.fill(line, width) for line in app.farewell.splitlines()))
    return code
