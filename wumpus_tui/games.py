"""The session's games as people see them: leaving one out of learning, the games list's rows,
and a round's "learned from" line (DESIGN §9).

Textual-free (plain functions on the session model), so the demonstration screen, the games
list and the results screen word these things alike, and tests need no terminal.
"""

from __future__ import annotations

from dataclasses import dataclass

from engine.session import RoundRecord, Session

GAME_OUTCOME_WORDS = {
    "goal": "reached the goal",
    "hole": "fell into a hole",
    "eaten": "caught by the monster",
    "timeout": "out of moves",
}
"""A game's outcome in a few words (a row of the games list)."""


def trained_rounds_using(session: Session, demo_id: str) -> list[int]:
    """Rounds that have already trained on this game (changing it no longer changes them)."""
    return [
        record.index
        for record in session.rounds
        if record.stages_done and demo_id in record.training_set
    ]


@dataclass(frozen=True)
class GameRow:
    """One game of the games list: its label, round, outcome, length, and whether it is out."""

    demo_id: str
    label: str
    round: int
    outcome: str
    steps: int
    excluded: bool
    used_by: tuple[int, ...]
    """Rounds already trained on it."""

    def text(self) -> str:
        """`game 4 · round 0 · fell into a hole · 7 steps · learned from in rounds 0, 2`: which
        rounds learned from it, so a game drawn again into a later round is seen to be."""
        steps = f"{self.steps} step{'s' if self.steps != 1 else ''}"
        if self.used_by:
            rounds = ", ".join(str(r) for r in self.used_by)
            used = f"learned from in round{'s' if len(self.used_by) != 1 else ''} {rounds}"
        else:
            used = ""
        if self.excluded:
            state = f"left out ({used})" if used else "left out"
        else:
            state = used or "will be learned from"
        outcome = GAME_OUTCOME_WORDS.get(self.outcome, self.outcome)
        return f"{self.label} · round {self.round} · {outcome} · {steps} · {state}"


def game_rows(session: Session) -> list[GameRow]:
    """Every finished game of the session, in the order played."""
    return [
        GameRow(
            demo_id=demo.id,
            label=session.game_label(demo.id),
            round=demo.round,
            outcome=demo.outcome,
            steps=demo.length,
            excluded=demo.excluded,
            used_by=tuple(trained_rounds_using(session, demo.id)),
        )
        for demo in session.demonstrations
    ]


def toggle_note(session: Session, row: GameRow) -> str:
    """What changing this game does, said after it changed."""
    label = row.label.capitalize()
    if row.used_by:
        rounds = ", ".join(str(r) for r in row.used_by)
        already = f"round{'s' if len(row.used_by) != 1 else ''} {rounds}"
        if row.excluded:
            return (
                f"{label} is left out: it will never be drawn into a later round ({already} "
                "already learned from it, and that stays as it was)."
            )
        return f"{label} is back in: later rounds may draw it again ({already} already used it)."
    if row.excluded:
        return f"{label} is left out: the agent will not learn from it."
    return f"{label} is back in: the agent will learn from it."


def _plural(n: int, word: str) -> str:
    return f"{n} {word}{'s' if n != 1 else ''}"


def learned_from_line(session: Session, record: RoundRecord) -> str:
    """The round's training set in plain words, with the weights and the games left out.

    E.g. "Learned from 15 games (won games count fully, lost games 0.3×, this round's new
    games 3×); drawn again from earlier rounds: game 2, game 7; left out: game 4", so the
    games an explanation names as "used again" can be found in the list.
    """
    ids = record.training_set
    if not ids:
        return ""
    loop = session.loop
    if loop.learner == "paper" or not record.training_weights:
        how = "every game counts the same"
    else:
        parts = ["won games count fully"]
        if loop.failure_weight != 1:
            parts.append(f"games that did not reach the goal {loop.failure_weight:g}×")
        if record.index > 0 and loop.recency_weight != 1:
            parts.append(f"this round's new games {loop.recency_weight:g}×")
        how = ", ".join(parts)
    line = f"Learned from {_plural(len(ids), 'game')} ({how})"
    in_set = set(ids)
    again = [
        session.game_label(d.id)
        for d in session.demonstrations
        if d.id in in_set and d.round < record.index
    ]
    if again:
        line += f"; drawn again from earlier rounds: {', '.join(again)}"
    left_out = [
        session.game_label(d.id)
        for d in session.demonstrations
        if d.round <= record.index and d.excluded and d.id not in in_set
    ]
    if left_out:
        line += f"; left out: {', '.join(left_out)}"
    later = [
        session.game_label(d.id) for d in session.demonstrations if d.excluded and d.id in in_set
    ]
    if later:
        line += f"; left out after this round learned from them: {', '.join(later)}"
    return line + "."
