"""The session's screens as a study participant sees them: the same screens with every way
out of their own session taken away, and no corrective round past the study's last.

Why subclasses that only narrow `check_action`: the participant plays the ordinary flow
(DESIGN §15), so the screens must stay the ordinary ones; a key the door takes away is
neither in the footer nor in help, and does nothing when pressed. The door
(`StudyDoor.screen_for`) picks these instead of the ordinary ones.
"""

from __future__ import annotations

from wumpus_tui.screens.demonstration import DemonstrationScreen
from wumpus_tui.screens.results import ResultsScreen


class StudyDemonstrationScreen(DemonstrationScreen):
    """The demonstration screen without Esc's "leave for the home screen" (there is none)."""

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        """Every key of the ordinary screen but leaving for home."""
        if action == "leave":
            return False
        return super().check_action(action, parameters)


class StudyResultsScreen(ResultsScreen):
    """The results screen without "home", and without "correct" at the study's last round
    (then only "finish" goes on: the rating, then the closing questions)."""

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        """The ordinary screen's keys, less home, and correct only while rounds are left."""
        if action == "home":
            return False
        door = self.wumpus.door
        if action == "correct" and door is not None and not door.may_correct(self.round_index):
            return False
        return super().check_action(action, parameters)
