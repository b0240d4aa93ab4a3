"""Where a session stands, derived from its content alone, so a resume lands at the right step.

Nothing like "current screen" is stored: the phase follows from the demonstrations and round
records, so it can never disagree with them (e.g. after a crash between two saves).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from engine.session.models import RoundRecord, Session

Phase = Literal["demonstrating", "training", "reviewing", "rating", "correcting", "finished"]
"""demonstrating: round 0's demonstrations; correcting: a later round's corrective ones;
training: demonstrations complete, the round's pipeline not finished; reviewing: results not
yet seen; rating: results seen, rating or choice missing; finished: the user stopped."""


@dataclass(frozen=True)
class SessionStatus:
    """The phase of a session and the numbers a resume or a listing needs."""

    phase: Phase
    """What the user (or the pipeline) does next."""
    round: int
    """The round concerned (the last round when finished)."""
    demonstrations_given: int
    """Demonstrations already given for this round and not excluded from learning."""
    demonstrations_needed: int
    """Demonstrations this round needs before training (one more than the loop's count
    while none of the round's included games reached the goal)."""
    rating: int | None = None
    """The round's rating, once given."""
    interview_done: bool = True
    """When finished: whether the closing questions were answered and saved (a quit can
    leave them half answered; the session then resumes at the questions)."""
    needs_a_win: bool = False
    """The round has its games, but none of the included ones reached the goal: it asks
    for another game instead of training on failures alone (DESIGN §9)."""
    excluded: int = 0
    """Games of this round the demonstrator excluded from learning."""

    def describe(self) -> str:
        """One line for listings and resume prompts, e.g. 'Demonstration 8 of 15'."""
        r, given, needed = self.round, self.demonstrations_given, self.demonstrations_needed
        extra = " (one that reaches the goal)" if self.needs_a_win else ""
        if self.phase == "demonstrating":
            return f"Demonstration {given + 1} of {needed}{extra}"
        if self.phase == "correcting":
            return f"Round {r}: corrective demonstration {given + 1} of {needed}{extra}"
        if self.phase == "training":
            return f"Round {r}: {given} demonstrations ready — not yet trained"
        if self.phase == "reviewing":
            return f"Round {r} trained — results not yet reviewed"
        if self.phase == "rating":
            if self.rating is None:
                return f"Round {r} reviewed — waiting for your rating"
            return f"Round {r} rated {self.rating} of 7 — choose: correct or finish"
        rounds = r + 1
        text = f"Finished after {rounds} round{'s' if rounds != 1 else ''}"
        return text if self.interview_done else f"{text} — closing questions not answered"


def round_complete(session: Session, record: RoundRecord) -> bool:
    """True when a round's pipeline has produced what its condition shows.

    'none' needs the evaluation, 'shap-only' also the SHAP summary, 'explained' also the
    explanation; anything less means training was interrupted and resumes.
    """
    if record.evaluation is None:
        return False
    if session.condition in ("shap-only", "explained") and record.shap is None:
        return False
    return not (session.condition == "explained" and record.explanation is None)


def session_status(session: Session) -> SessionStatus:
    """Derive the `SessionStatus` of `session` from its demonstrations and rounds."""
    rounds = session.rounds
    finished_at = next((rec.index for rec in rounds if rec.choice == "finish"), None)
    if finished_at is None and session.interview is not None:
        finished_at = max(len(rounds) - 1, 0)
    if finished_at is not None:
        record = rounds[finished_at] if finished_at < len(rounds) else None
        interview = session.interview
        return SessionStatus(
            "finished",
            finished_at,
            0,
            0,
            rating=record.rating if record else None,
            interview_done=interview is not None and interview.completed_at is not None,
        )

    current = 0
    while current < len(rounds) and rounds[current].choice == "correct":
        current += 1
    loop = session.loop
    needed = loop.initial_demonstrations if current == 0 else loop.corrective_demonstrations
    games = session.demonstrations_of_round(current)
    included = [demo for demo in games if not demo.excluded]
    excluded = len(games) - len(included)
    given = len(included)
    record = rounds[current] if current < len(rounds) else None
    untrained = record is None or not record.stages_done
    needs_a_win = untrained and given >= needed and not any(d.outcome == "goal" for d in included)
    if needs_a_win:
        needed = given + 1

    if given < needed and untrained:
        phase: Phase = "demonstrating" if current == 0 else "correcting"
        return SessionStatus(
            phase, current, given, needed, needs_a_win=needs_a_win, excluded=excluded
        )
    if record is None or not round_complete(session, record):
        return SessionStatus("training", current, given, needed, excluded=excluded)
    if record.rating is None and "reviewed" not in record.stages_done:
        return SessionStatus("reviewing", current, given, needed, excluded=excluded)
    return SessionStatus("rating", current, given, needed, rating=record.rating, excluded=excluded)
