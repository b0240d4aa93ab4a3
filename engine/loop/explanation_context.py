"""What an explainer is told about a saved round (`explanation_context`).

Used by the round pipeline and by the consistency test, so both ask about the same numbers:
the round's SHAP summary and results, the earlier rounds' results, how the games it learned
from ended, and the games the person left out.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from engine.session.models import Session

if TYPE_CHECKING:
    from engine.explanation import ExplanationContext


def explanation_context(session: Session, index: int) -> ExplanationContext:
    """What an explainer is told about round `index` (its SHAP summary, results, history).

    Used by the pipeline and by the consistency test, so both ask about the same numbers.
    Raises ValueError when the round has no SHAP summary or evaluation yet.
    """
    from engine.explanation import ExplanationContext

    record = session.rounds[index]
    if record.shap is None or record.evaluation is None:
        raise ValueError(
            f"round {index} of session {session.id} has no Shapley values or results yet"
        )
    previous = tuple(r.evaluation for r in session.rounds[:index] if r.evaluation is not None)
    weights = record.training_weights
    outcomes: dict[str, int] = {}
    stalled: list[str] = []
    for demo_id in record.training_set:
        if weights.get(demo_id, 1.0) > 0:
            outcome = session.demonstration(demo_id).outcome
            outcomes[outcome] = outcomes.get(outcome, 0) + 1
            if outcome == "timeout":
                stalled.append(session.game_label(demo_id))
    # Left out of this round: excluded games it could have learned from (its own or earlier
    # rounds') and did not; a game excluded after the round trained on it was still learned.
    trained = set(record.training_set)
    excluded = tuple(
        session.game_label(d.id)
        for d in session.demonstrations
        if d.excluded and d.round <= index and d.id not in trained
    )
    return ExplanationContext(
        world=session.world.to_config(),
        summary=tuple(record.shap),
        evaluation=record.evaluation,
        round_number=index,
        previous=previous,
        training_outcomes=outcomes,
        excluded_games=excluded,
        stalled_games=tuple(stalled),
    )
