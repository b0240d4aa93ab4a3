"""Advice a person can act on, through the real round pipeline (DESIGN §8): 15 optimal games
on ice that does not slip make an agent at its best, which is told so and given nothing to
change; the games an explanation names are the session's own numbers, with their rounds."""

from __future__ import annotations

import pytest

from engine.loop.explanation_context import explanation_context, round_standing
from engine.loop.pipeline import RoundOptions, run_round
from engine.session import LoopSettings, Session, WorldSettings
from engine.simulation import simulate_demonstrations


def _session(kind: str, slip: float = 0.0) -> Session:
    session = Session(
        id=f"advice-{kind}",
        name="advice test",
        condition="explained",
        world=WorldSettings(slip=slip),
        loop=LoopSettings(episodes=200, seed=0),
    )
    demos = simulate_demonstrations(session.world.to_config(), kind, 15, 0)
    return session.changed(demonstrations=demos)


@pytest.fixture(scope="module")
def optimal_round() -> Session:
    """Round 0 learned from 15 optimal games at slip 0, evaluated exactly."""
    return run_round(_session("optimal"), options=RoundOptions(exact_evaluation=True))


def test_fifteen_optimal_games_make_an_agent_at_its_best(optimal_round: Session) -> None:
    record = optimal_round.rounds[0]
    standing = round_standing(optimal_round, 0)
    assert standing is not None and standing.at_best, record.evaluation
    explanation = record.explanation
    assert explanation is not None
    assert explanation.recommendations == ()
    assert explanation.markdown.startswith(
        "The agent is at its best: it wins as often as anyone can on this map"
    )
    assert "wrong for the task" not in explanation.markdown
    assert "✗" not in explanation.markdown
    assert "wrong" not in explanation.assessments.values()
    assert explanation.checks == ()


def test_the_standing_is_decided_on_exact_figures_even_when_sampled() -> None:
    """The app evaluates by sampling; the standing re-evaluates the saved policy exactly."""
    session = run_round(
        _session("naive"), options=RoundOptions(episodes=50, exact_evaluation=False)
    )
    record = session.rounds[0]
    assert record.evaluation is not None and record.evaluation.episodes == 50
    context = explanation_context(session, 0)
    assert context.agent_exact is not None and context.agent_exact.episodes == 0
    standing = round_standing(session, 0)
    assert standing is not None and standing.agent == context.agent_exact
    assert record.explanation is not None
    assert record.explanation.markdown.startswith(standing.sentence())
    labels = {session.game_label(d) for d in record.training_set}
    assert {game.label for game in context.training_games} == labels
    assert context.first_round_games == 15
    assert not any(game.drawn_again for game in context.training_games)
