"""What an explainer is told about a saved round (`explanation_context`), and where the round's
agent stands against the best of its world (`round_standing`).

Used by the round pipeline, the consistency test and the results screen, so all of them see
the same numbers: the round's SHAP summary and results, the agent's exact results, the earlier
rounds' results, every game it learned from (named as the person knows it, with its round and
whether it was drawn again), and the games the person left out.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from engine.session.models import Session

if TYPE_CHECKING:
    from engine.evaluation_result import EvaluationResult
    from engine.explanation import ExplanationContext
    from engine.explanation.standing import Standing


def exact_results(session: Session, index: int) -> EvaluationResult | None:
    """Round `index`'s agent evaluated exactly: the stored evaluation when it is exact, else
    its saved policy by dynamic programming (milliseconds on the 4x4 map); None when the
    round has neither yet. Why: "at its best" is decided on exact figures, and a sampled win
    rate of 1000 games strays by about 0.013 around them."""
    import numpy as np

    from engine.planning import exact_evaluation

    record = session.rounds[index]
    if record.evaluation is not None and record.evaluation.episodes == 0:
        return record.evaluation
    if record.policy is None:
        return record.evaluation
    return exact_evaluation(session.world.to_config(), np.asarray(record.policy, dtype=int))


def round_standing(session: Session, index: int) -> Standing | None:
    """Where round `index`'s agent stands against the best this world allows (None before the
    round is evaluated): what the explanation says first and the results screen shows."""
    from engine.explanation.standing import standing_of

    agent = exact_results(session, index)
    return None if agent is None else standing_of(session.world.to_config(), agent)


def explanation_context(session: Session, index: int) -> ExplanationContext:
    """What an explainer is told about round `index` (its SHAP summary, results, history).

    Used by the pipeline and by the consistency test, so both ask about the same numbers.
    Raises ValueError when the round has no SHAP summary or evaluation yet.
    """
    from engine.explanation import ExplanationContext
    from engine.explanation.context import TrainingGame

    record = session.rounds[index]
    if record.shap is None or record.evaluation is None:
        raise ValueError(
            f"round {index} of session {session.id} has no Shapley values or results yet"
        )
    previous = tuple(r.evaluation for r in session.rounds[:index] if r.evaluation is not None)
    weights = record.training_weights
    learned = {d for d in record.training_set if weights.get(d, 1.0) > 0}
    games: list[TrainingGame] = []  # in the order played, as the games list shows them
    for demo in session.demonstrations:
        if demo.id in learned:
            games.append(
                TrainingGame(
                    label=session.game_label(demo.id),
                    round=demo.round,
                    outcome=demo.outcome,
                    drawn_again=demo.round < index,
                )
            )
    stalled = [game.label for game in games if game.outcome == "timeout"]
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
        excluded_games=excluded,
        stalled_games=tuple(stalled),
        training_games=tuple(games),
        agent_exact=exact_results(session, index),
        first_round_games=len(session.demonstrations_of_round(0)) or None,
    )
