"""Explanations for people's rounds (DESIGN §8, issue 11): running out of moves is explained,
advice starts with what cost the most games, the text has no statistics words, and the games
the person left out are named, in the offline text and in the prompt alike."""

from __future__ import annotations

from dataclasses import replace

from explanation_helpers import make_context

from engine.evaluation_result import EvaluationResult
from engine.explanation import OfflineExplainer
from engine.explanation.context import build_prompt

STANDING_STILL = EvaluationResult(
    mean_return=-100.0,
    win_rate=0.0,
    eaten_rate=0.0,
    hole_rate=0.0,
    timeout_rate=1.0,
    episodes=1000,
)
"""The hand-played round 1 of issue 11: the agent stood still in every game."""


def _explain(**changes: object):  # type: ignore[no-untyped-def]
    return OfflineExplainer().explain(replace(make_context(), **changes))


def test_an_agent_that_stands_still_is_told_to_head_for_the_goal() -> None:
    explanation = _explain(evaluation=STANDING_STILL)
    first = explanation.recommendations[0]
    assert (first.feature, first.change) == ("distance_to_goal", "closer")
    assert "ran out of moves (it stood still or walked in circles) in 100 of 100" in first.advice
    assert "not for standing still" in first.advice
    assert "ran out of moves" in explanation.markdown
    assert explanation.checks == ()


def test_advice_starts_with_the_outcome_that_cost_the_most_games() -> None:
    holes_first = EvaluationResult(
        mean_return=-5.0,
        win_rate=0.2,
        eaten_rate=0.15,
        hole_rate=0.55,
        timeout_rate=0.1,
        episodes=1000,
    )
    order = [r.feature for r in _explain(evaluation=holes_first).recommendations]
    assert order[:3] == ["distance_to_hole", "distance_to_monster", "distance_to_goal"]
    caught_first = holes_first.model_copy(
        update={"eaten_rate": 0.6, "hole_rate": 0.1, "timeout_rate": 0.1}
    )
    order = [r.feature for r in _explain(evaluation=caught_first).recommendations]
    assert order[0] == "distance_to_monster"


def test_the_games_learned_from_count_too() -> None:
    """An agent below its best that is never caught in its test games still hears that a
    third of the person's games were caught: those games are drawn again into later rounds."""
    never_caught = STANDING_STILL.model_copy(
        update={"win_rate": 0.6, "timeout_rate": 0.0, "hole_rate": 0.4, "mean_return": 20.0}
    )
    rhos = {
        "distance_to_goal": -0.8,
        "distance_to_hole": 0.5,
        "monster_location": 0.0,
        "distance_to_monster": 0.6,
        "agent_location": 0.1,
    }
    context = replace(
        make_context(rhos),
        evaluation=never_caught,
        training_outcomes={"goal": 10, "eaten": 5},
    )
    explanation = OfflineExplainer().explain(context)
    advice = {r.feature: r.advice for r in explanation.recommendations}
    assert (
        "5 of the games it learned from were caught by the monster" in advice["distance_to_monster"]
    )
    assert "learned from 15 of your games; 10 of them reached the goal" in explanation.markdown
    assert explanation.checks == ()


def test_plain_words_with_the_numbers_kept_in_a_details_part() -> None:
    explanation = _explain()
    text, details = explanation.markdown.split("## Details")
    for word in ("rho", "Shapley", "correlation"):
        assert word not in text
    assert "direction" in details and "importance" in details
    assert text.count("## ") == 3  # the three sections of DESIGN §8, then the details


def test_excluded_games_are_named_in_the_text_and_the_prompt() -> None:
    context = replace(
        make_context(),
        training_outcomes={"goal": 7, "hole": 4, "eaten": 3, "timeout": 1},
        excluded_games=("game 4", "game 9"),
    )
    markdown = OfflineExplainer().explain(context).markdown
    assert "You left game 4, game 9 out of learning" in markdown
    prompt = build_prompt(context)
    assert "excluded these games from learning" in prompt and "game 4, game 9" in prompt
    assert "1 (7%) ran out of moves" in prompt
    assert "timeout" not in markdown  # people's words, not the outcome's key
    assert 'do not\nwrite "rho", "Shapley" or "correlation" in it' in prompt


def test_a_stalled_game_is_named_with_the_way_to_leave_it_out() -> None:
    context = replace(
        make_context(), training_outcomes={"goal": 14, "timeout": 1}, stalled_games=("game 16",)
    )
    markdown = OfflineExplainer().explain(context).markdown
    assert "- Game 16 ran out of moves" in markdown and "leave it out of learning (g" in markdown
    assert "These games the agent learned from ran out of moves: game 16." in build_prompt(context)
    assert "Game 16" not in OfflineExplainer().explain(make_context()).markdown


def test_only_games_a_round_could_have_used_and_did_not_are_named_as_left_out() -> None:
    """A game excluded after a round trained on it, or one from a later round, was not left
    out of that round: the explanation of round 0 names neither."""
    import sys
    from pathlib import Path

    from engine.loop.explanation_context import explanation_context

    examples = Path(__file__).resolve().parents[3] / "sessions"
    sys.path.insert(0, str(examples))
    try:
        import make_examples
    finally:
        sys.path.remove(str(examples))
    session = make_examples.two_round_example()
    later = next(d.id for d in session.demonstrations if d.round == 1)
    session = session.with_excluded("d001", True).with_excluded(later, True)
    assert explanation_context(session, 0).excluded_games == ()
    first = explanation_context(session, 1)
    assert session.game_label(later) not in first.excluded_games
    assert ("game 2" in first.excluded_games) == ("d001" not in session.rounds[1].training_set)
