"""Study folders for the door's tests: a real `engine.study.Study` with participants, their
sessions built at a given phase, and the door's App as tests run it.

Why the real study (not a fake): the door's promises (a wrong code reads the same, the wait
is shared, a decline stores only that fact) are the study's; a fake would test itself.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from engine.session import LoopSettings, Session
from engine.stages import Stage
from engine.study import Study, StudySettings
from tests.tui.fakes import add_demonstrations, fake_round_runner, fill_round, fixed_clock
from wumpus_tui.app import WumpusApp
from wumpus_tui.study_door import make_door_app

SMALL_LOOP = LoopSettings(initial_demonstrations=2, corrective_demonstrations=1)
"""A round of 2 games and corrective rounds of 1: a whole study in a few key presses."""


@dataclass(frozen=True)
class StudyFolder:
    """A study made for a test, with its participants' codes (printed once, kept here)."""

    study: Study
    codes: dict[str, str]
    """Participant id → code as shown ("ABCD-EFGH")."""

    @property
    def folder(self) -> Path:
        return self.study.folder


def make_study(
    folder: Path,
    *,
    participants: int = 2,
    max_rounds: int = 1,
    condition: str | None = "explained",
    title: str = "Teaching study",
) -> StudyFolder:
    """A study in `folder` with `participants` (all in `condition` unless None: balanced)."""
    settings = StudySettings(title=title, loop=SMALL_LOOP, max_rounds=max_rounds)
    study = Study.create(folder, settings)
    added = study.add_participants(participants, condition=condition)
    return StudyFolder(study, {new.participant.id: new.code for new in added})


def door_app(folder: Path, **options: object) -> WumpusApp:
    """The door's App as tests run it: fixed seed and clock, the fake pipeline."""
    options.setdefault("round_runner", fake_round_runner())
    options.setdefault("replay_autoplay", False)
    options.setdefault("warm_up", False)
    return make_door_app(folder, seed=0, clock=fixed_clock, **options)


def agreed_session(made: StudyFolder, participant_id: str) -> Session:
    """The participant's session as the door first makes it (consent agreed)."""
    study = made.study
    participant = study.record_consent(participant_id, True)
    current = study.open_participant_session(participant)
    try:
        return current.session
    finally:
        current.close()


def save_at(made: StudyFolder, session: Session) -> None:
    """Write `session` as the participant's session file (no door is open)."""
    made.study.store.save(session)


def session_at(made: StudyFolder, participant_id: str, phase: str) -> Session:
    """The participant's session at `phase`, saved: 'playing' (1 of 2 games), 'training'
    (2 good games, not trained), 'results' (round 0 trained), 'last-results' (the study's
    last round trained, reviewed), 'interview' (finished, questions open), 'done'
    (finished, questions answered)."""
    from engine.session import Interview
    from engine.simulation import simulate_demonstrations

    session = agreed_session(made, participant_id)
    if phase == "training":
        games = simulate_demonstrations(session.world.to_config(), "optimal", 2, 0)
        session = session.changed(demonstrations=games)
        save_at(made, session)
        return session
    session = add_demonstrations(session, 1, 0)
    if phase != "playing":
        session = add_demonstrations(session, 1, 0, seed=1)
        session = fill_round(session, 0)
    last = made.study.settings.max_rounds
    if phase in ("last-results", "interview", "done"):
        for index in range(1, last + 1):
            stages = [*session.rounds[index - 1].stages_done, Stage.REVIEW, Stage.RATE]
            session = session.with_round_changes(
                index - 1, rating=4, choice="correct", stages_done=stages
            )
            session = add_demonstrations(session, 1, index, seed=index)
            session = fill_round(session, index)
        stages = [*session.rounds[-1].stages_done, Stage.REVIEW]
        session = session.with_round_changes(-1, stages_done=stages)
    if phase in ("interview", "done"):
        stages = [*session.rounds[-1].stages_done, Stage.RATE]
        session = session.with_round_changes(-1, rating=5, choice="finish", stages_done=stages)
    if phase == "done":
        session = session.changed(
            interview=Interview(answers={}, completed_at="2025-01-01T10:00:00+00:00")
        )
    save_at(made, session)
    return session
