"""Advice a person can act on (DESIGN §8): the standing against the best said first, no advice
for an agent at its best, advice only for losses that happened with the games named, and the
checks that flag advice against the figures or against itself, in a fixture LLM reply."""

from __future__ import annotations

from dataclasses import replace

import pytest
from explanation_helpers import make_context, world

from engine.evaluation_result import EvaluationResult
from engine.explanation import OfflineExplainer, build_prompt, check_explanation
from engine.explanation.consistency import consistency_of
from engine.explanation.context import ExplanationContext, TrainingGame
from engine.explanation.standing import best_win_rate
from engine.explanation.types import Explanation, Recommendation


def _results(win: float, eaten: float = 0.0, hole: float = 0.0, timeout: float = 0.0):
    return EvaluationResult(
        mean_return=40.0 * win,
        win_rate=win,
        eaten_rate=eaten,
        hole_rate=hole,
        timeout_rate=timeout,
        episodes=0,
    )


def _at_best(slip: float = 0.1) -> ExplanationContext:
    """The default round (drawn toward the monster: 'wrong'), its agent at the optimum."""
    best = best_win_rate(world(slip))
    lost = 1.0 - best
    return replace(
        make_context(),
        world=world(slip),
        evaluation=_results(best, eaten=lost / 2, hole=lost / 2),
        training_outcomes={"goal": 10, "eaten": 3, "hole": 2},
    )


@pytest.mark.parametrize("slip", [0.0, 0.1, 0.2])
def test_an_agent_at_its_best_is_told_so_first_and_given_no_advice(slip: float) -> None:
    explanation = OfflineExplainer().explain(_at_best(slip))
    first = explanation.markdown.splitlines()[0]
    assert first.startswith("The agent is at its best: it wins as often as anyone can on")
    assert "You can finish now" in first
    assert explanation.recommendations == ()
    assert "wrong for the task" not in explanation.markdown  # the monster's pull is "wrong"
    assert "wrong" not in explanation.assessments.values()
    assert "✗" not in explanation.markdown
    assert "Nothing needs to change: the agent is at its best" in explanation.markdown
    assert explanation.checks == ()


def test_at_its_best_needs_never_running_out_of_moves() -> None:
    context = replace(_at_best(0.0), evaluation=_results(0.99, timeout=0.01))
    assert not context.standing.at_best
    assert OfflineExplainer().explain(context).recommendations != ()


def test_below_its_best_the_text_says_how_far_in_games_of_100() -> None:
    context = replace(make_context(), world=world(0.1))  # wins 31%, the best is 79%
    markdown = OfflineExplainer().explain(context).markdown
    assert markdown.startswith(
        "The agent wins 31 of 100 games; the best possible here is about 79, so it is 48 games "
        "of 100 short of its best."
    )


def test_the_best_win_rate_is_the_exact_optimum() -> None:
    assert best_win_rate(world(0.0)) == pytest.approx(1.0, abs=1e-6)
    assert best_win_rate(world(0.1)) == pytest.approx(0.7918, abs=1e-3)
    assert best_win_rate(world(0.2)) == pytest.approx(0.6042, abs=1e-3)
    hits = best_win_rate.cache_info().hits
    best_win_rate(world(0.1))
    assert best_win_rate.cache_info().hits == hits + 1  # computed once per world


def test_no_advice_for_a_loss_that_never_happened() -> None:
    """Round 2 of the hand-played session: the goal's pull reads weak, but the agent never
    runs out of moves, so nothing is said about heading for the goal, and no text says it
    ignores the goal."""
    rhos = {
        "distance_to_goal": 0.05,
        "distance_to_hole": 0.5,
        "monster_location": 0.0,
        "distance_to_monster": 0.6,
        "agent_location": 0.4,
    }
    context = replace(
        make_context(rhos),
        world=world(0.0),
        evaluation=_results(0.9, eaten=0.1),
        training_outcomes={"goal": 14, "eaten": 1},
    )
    explanation = OfflineExplainer().explain(context)
    assert [r.feature for r in explanation.recommendations] == ["distance_to_monster"]
    assert "It costs no games: it never runs out of moves." in explanation.markdown
    assert "nearer to it" not in explanation.markdown
    assert explanation.checks == ()


GAMES = (
    TrainingGame("game 2", 0, "eaten", drawn_again=True),
    TrainingGame("game 4", 0, "eaten", drawn_again=True),
    TrainingGame("game 9", 0, "goal", drawn_again=True),
    TrainingGame("game 16", 1, "eaten"),
    TrainingGame("game 17", 1, "goal"),
)


def test_advice_names_the_games_with_their_rounds_and_says_when_drawn_again() -> None:
    context = replace(
        make_context(),
        round_number=1,
        training_games=GAMES,
        first_round_games=15,
        excluded_games=("game 6",),
    )
    assert context.training_outcomes == {"eaten": 3, "goal": 2}
    explanation = OfflineExplainer().explain(context)
    monster = next(r for r in explanation.recommendations if r.feature == "distance_to_monster")
    assert (
        "Of the games it learned from, game 2, game 4 and game 16 were caught by the monster "
        "(game 2 and game 4, from your first 15, were used again)" in monster.advice
    )
    markdown = explanation.markdown
    assert "Drawn again from earlier rounds: game 2, game 4 and game 9, from your first 15" in (
        markdown
    )
    assert "You left game 6 out of learning, so the agent did not learn from it." in markdown
    single = replace(context, training_games=GAMES[1:2] + GAMES[3:])
    assert "(game 4, from your first 15, was used again)" in (
        OfflineExplainer().explain(single).recommendations[0].advice
    )


def test_the_prompt_carries_the_best_the_gap_and_the_games_drawn_again() -> None:
    context = replace(make_context(), world=world(0.1), training_games=GAMES, first_round_games=15)
    prompt = build_prompt(context)
    assert "the best win rate any way of playing reaches on this map: 79.2%" in prompt
    assert "gap to the best: 48 games of 100" in prompt
    assert "- game 4: drawn again from round 0, was caught by the monster" in prompt
    assert "- game 16: played in round 1, was caught by the monster" in prompt
    assert "3 of them were drawn again from earlier rounds (game 2, game 4, game 9)" in prompt
    assert "THE AGENT IS AT ITS BEST" not in prompt
    assert "THE AGENT IS AT ITS BEST" in build_prompt(_at_best())
    assert '"no change needed" is\n  an answer' in prompt


def _reply(markdown: str, *recs: tuple[str, str, str], wrong: str | None = None) -> Explanation:
    return Explanation(
        backend="gemini",
        model="fake",
        markdown=markdown,
        assessments={wrong: "wrong"} if wrong else {},
        recommendations=tuple(Recommendation(feature=f, change=c, advice=a) for f, c, a in recs),
    )


def _kinds(explanation: Explanation, context: ExplanationContext) -> list[tuple[str, str | None]]:
    checks = check_explanation(explanation, context.summary, context=context)
    return [(c.kind, c.feature) for c in checks if c.kind != "information"]


def test_a_recommendation_for_an_agent_at_its_best_is_needless() -> None:
    context = _at_best()
    reply = _reply(
        "## What to change in the demonstrations\n- Keep away from the monster.",
        ("distance_to_monster", "farther", "Keep away from the monster."),
        wrong="distance_to_monster",
    )
    assert _kinds(reply, context) == [
        ("needless_change", "distance_to_monster"),
        ("needless_change", "distance_to_monster"),
    ]
    assert _kinds(_reply("It plays as well as it can."), context) == []


def test_claiming_the_agent_ignores_what_never_costs_it_a_game_is_against_the_figures() -> None:
    """The hand-played round 2: at 100% the text said "it hardly takes the goal into account
    yet"; the agent never ran out of moves."""
    context = replace(make_context(), evaluation=_results(0.6, eaten=0.4))
    for text, feature in (
        ("It hardly takes the goal into account yet.", "distance_to_goal"),
        ("The agent ignores the holes.", "distance_to_hole"),
        ("The agent does not yet avoid the holes, it seems.", "distance_to_hole"),
    ):
        assert _kinds(_reply(text), context) == [("against_figures", feature)], text
    # True claims, instructions and descriptions are not flagged.
    assert _kinds(_reply("The agent ignores the monster."), context) == []
    assert _kinds(_reply("Do not ignore the goal."), context) == []
    assert _kinds(_reply("It never falls into a hole."), context) == []
    goal = _reply("Head for the goal.", ("distance_to_goal", "closer", "Head for the goal."))
    assert _kinds(goal, context) == [("against_figures", "distance_to_goal")]


def test_two_pieces_of_advice_that_pull_opposite_ways_are_a_self_contradiction() -> None:
    """The hand-played round 2: "make each move bring you nearer to it" next to "wait or go
    around … even if it takes longer"."""
    context = replace(make_context(), evaluation=_results(0.6, eaten=0.3, timeout=0.1))
    reply = _reply(
        "text",
        ("distance_to_goal", "closer", "Make each move bring you nearer to it."),
        ("distance_to_monster", "farther", "Wait or go around, even if it takes longer."),
    )
    assert _kinds(reply, context) == [("self_contradiction", None)]
    opposite = _reply(
        "text",
        ("distance_to_monster", "farther", "Keep away."),
        ("distance_to_monster", "closer", "Go nearer."),
    )
    assert ("self_contradiction", "distance_to_monster") in _kinds(opposite, context)
    in_prose = _reply(
        "## What to change in the demonstrations\n- Take the shortest path every time.\n"
        "- Go around the monster when it is near.\n"
    )
    assert _kinds(in_prose, context) == [("self_contradiction", None)]
    one_piece = _reply("text", ("distance_to_monster", "farther", "Wait or go around the monster."))
    assert _kinds(one_piece, context) == []


def test_a_flagged_llm_reply_keeps_its_flags(monkeypatch: pytest.MonkeyPatch) -> None:
    """The LLM explainer runs the same checks on its reply, with the round's context."""
    import json

    from engine.explanation.llm import LLMExplainer
    from engine.explanation.settings import ExplainerSettings

    reply = {
        "markdown": "## What to change in the demonstrations\n- Keep away from the monster.",
        "effects": {item.name: item.effect for item in make_context().summary},
        "recommendations": [
            {"feature": "distance_to_monster", "change": "farther", "advice": "Keep away."}
        ],
    }
    explainer = LLMExplainer(
        backend="gemini",
        model="fake",
        settings=ExplainerSettings(explainer="gemini"),
        request=lambda prompt, timeout, names: json.dumps(reply),
    )
    explanation = explainer.explain(_at_best())
    assert explanation.backend == "gemini"
    assert [c.kind for c in explanation.checks if c.kind == "needless_change"] == [
        "needless_change"
    ]


def test_consistency_counts_no_change_as_an_answer() -> None:
    none = Explanation(backend="openai", model="m", markdown="t")
    some = _reply("t", ("distance_to_monster", "farther", "a"))
    result = consistency_of([none, none, none, some], ["distance_to_monster"])
    assert result.no_change_share == 0.75
    assert result.modal_set == () and result.modal_set_share == 0.75
    assert result.to_dict()["no_change_share"] == 0.75
