"""The offline explainer follows the numbers, advises only playing well, and speaks plainly."""

from __future__ import annotations

import re
from dataclasses import replace

import pytest
from explanation_helpers import NAMES, make_context, world
from hypothesis import given
from hypothesis import strategies as st

from engine.attribution.types import FeatureSummary
from engine.errors import Cancelled
from engine.evaluation_result import EvaluationResult
from engine.explanation import OFFLINE_MODEL, OfflineExplainer, check_explanation, make_explainer
from engine.explanation.catalogue import feature_catalogue
from engine.explanation.checks import HARMFUL_CHANGES, advises_failure
from engine.explanation.context import ExplanationContext
from engine.explanation.offline import OUTCOME_ADVICE_RATE
from engine.explanation.standing import NEVER_RATE

INTENT = {
    "distance_to_goal": "falls",
    "distance_to_hole": "rises",
    "monster_location": None,
    "distance_to_monster": "rises",
    "agent_location": None,
}
TOWARD = {"falls": "closer", "rises": "farther"}


def _effect(rho: float | None, share: float) -> str:
    """DESIGN §7's rule."""
    if rho is None or abs(rho) < 0.2 or share < 0.05:
        return "negligible"
    return "rises" if rho > 0 else "falls"


@st.composite
def contexts(draw: st.DrawFn) -> ExplanationContext:
    """Random summaries whose effects follow §7, with random metrics."""
    rhos = [draw(st.one_of(st.none(), st.floats(-1, 1))) for _ in NAMES]
    mean_abs = [draw(st.floats(0, 5)) for _ in NAMES]
    total = sum(mean_abs)
    summary = tuple(
        FeatureSummary(
            name=name,
            mean=draw(st.floats(-3, 3)),
            std=draw(st.floats(0, 3)),
            mean_abs=m,
            direction=rho,
            effect=_effect(rho, m / total if total else 0.0),
        )
        for name, rho, m in zip(NAMES, rhos, mean_abs, strict=True)
    )
    rates = draw(st.lists(st.floats(0, 1), min_size=4, max_size=4).filter(lambda r: sum(r) > 0))
    rates = [r / sum(rates) for r in rates]
    evaluation = EvaluationResult(
        mean_return=draw(st.floats(-100, 50)),
        win_rate=min(rates[0], 1.0),
        eaten_rate=min(rates[1], 1.0),
        hole_rate=min(rates[2], 1.0),
        timeout_rate=min(rates[3], 1.0),
        episodes=draw(st.sampled_from([0, 1000])),
    )
    slip = draw(st.sampled_from([0.0, 0.1, 0.2]))
    outcomes = draw(
        st.dictionaries(st.sampled_from(["goal", "hole", "eaten", "timeout"]), st.integers(0, 15))
    )
    excluded = tuple(draw(st.lists(st.sampled_from(["game 2", "game 9"]), unique=True)))
    return ExplanationContext(
        world(slip), summary, evaluation, 0, (), training_outcomes=outcomes, excluded_games=excluded
    )


def _line_of(markdown: str, name: str) -> str:
    """The 'what the values say' bullet of feature `name`."""
    section = markdown.split("## What the values say about the model")[1].split("## What to")[0]
    titles = {
        "distance_to_goal": "Distance to the goal",
        "distance_to_hole": "Distance to the nearest hole",
        "distance_to_monster": "Distance to the monster",
        "monster_location": "Where the monster is",
        "agent_location": "Where the agent is",
    }
    return next(line for line in section.splitlines() if f"**{titles[name]}**" in line)


@given(contexts())
def test_offline_never_contradicts_the_numbers(context: ExplanationContext) -> None:
    explanation = OfflineExplainer().explain(context)
    summary = {item.name: item for item in context.summary}
    assert explanation.effects == {name: item.effect for name, item in summary.items()}
    assert check_explanation(explanation, context.summary, context=context) == ()
    assert explanation.checks == ()
    at_best = context.standing.at_best
    assert explanation.markdown.startswith(context.standing.sentence())
    assert advises_failure(explanation.markdown) is None
    for name, item in summary.items():
        line = _line_of(explanation.markdown, name).split(" That ")[0].split(" It costs")[0]
        if item.effect == "negligible":
            total = sum(other.mean_abs for other in context.summary)
            share = item.mean_abs / total if total else 0.0
            if share < 0.05:
                wanted = "hardly pays attention"
            elif item.direction is None:
                wanted = "too few different values"
            else:
                wanted = "in no clear direction"
            assert wanted in line
        elif name.startswith("distance"):
            assert ("drawn toward" in line) == (item.effect == "falls")
            assert ("pushed away" in line) == (item.effect == "rises")
        else:
            expected = "bottom-right" if item.effect == "rises" else "top-left"
            assert expected in line
        intent = INTENT[name]
        if at_best:
            assert explanation.assessments[name] == "unclear"
            assert "wrong for the task" not in explanation.markdown
        elif intent is None or item.effect == "negligible":
            assert explanation.assessments[name] == "unclear"
        else:
            assert explanation.assessments[name] == ("right" if item.effect == intent else "wrong")
    wanted = {rec.feature: rec.change for rec in explanation.recommendations}
    for rec in explanation.recommendations:
        assert (rec.feature, rec.change) not in HARMFUL_CHANGES
        assert advises_failure(rec.advice) is None
        assert rec.change == TOWARD[INTENT[rec.feature]]
    counts = context.training_outcomes
    games = sum(counts.values()) or 1
    ev = context.evaluation
    lost = {
        "distance_to_monster": (ev.eaten_rate, counts.get("eaten", 0)),
        "distance_to_hole": (ev.hole_rate, counts.get("hole", 0)),
        "distance_to_goal": (ev.timeout_rate, counts.get("timeout", 0)),
    }
    for name, item in summary.items():
        if name not in lost:
            assert name not in wanted
            continue
        rate, n = lost[name]
        happened = rate >= NEVER_RATE or n > 0
        needs_change = item.effect != INTENT[name] or max(rate, n / games) >= OUTCOME_ADVICE_RATE
        assert (name in wanted) == (needs_change and happened and not at_best)
    costs = [
        max(lost[r.feature][0], lost[r.feature][1] / games) for r in explanation.recommendations
    ]
    assert costs == sorted(costs, reverse=True)  # the costliest first
    assert re.search(r"\bindex\b", explanation.markdown, re.IGNORECASE) is None
    assert explanation.importance is not None and set(explanation.importance) == set(NAMES)


def test_drawn_toward_monster_gets_farther_in_plain_words() -> None:
    explanation = OfflineExplainer().explain(make_context())
    assert explanation.backend == "offline" and explanation.model == OFFLINE_MODEL
    assert explanation.effects["distance_to_monster"] == "falls"
    assert explanation.assessments["distance_to_monster"] == "wrong"
    monster = [r for r in explanation.recommendations if r.feature == "distance_to_monster"]
    assert [r.change for r in monster] == ["farther"]
    advice = monster[0].advice
    assert "Keep well away from the monster" in advice and "wait or go around" in advice
    assert "caught by the monster in 41 of 100 games" in advice
    assert explanation.recommendations[0].feature == "distance_to_monster"  # the wrong one first
    md = explanation.markdown
    for section in (
        "## What each feature means",
        "## What the values say about the model",
        "## What to change in the demonstrations",
    ):
        assert section in md
    assert "drawn toward the monster" in md and "That is wrong for the task" in md
    assert "toward the bottom-right of the map" in md  # agent_location rises, in grid words
    assert "won 31% of the time" in md and "up from 10% last round" in md
    assert advises_failure(md) is None


ALL_RIGHT = {
    "distance_to_goal": -0.9,
    "distance_to_hole": 0.5,
    "monster_location": None,
    "distance_to_monster": 0.7,
    "agent_location": -0.3,
}
"""Directions that all agree with the task's intent."""


def test_all_right_asks_for_no_change() -> None:
    context = make_context(ALL_RIGHT)
    winning = EvaluationResult(
        mean_return=40.0,
        win_rate=0.95,
        eaten_rate=0.03,
        hole_rate=0.02,
        timeout_rate=0.0,
        episodes=1000,
    )
    explanation = OfflineExplainer().explain(replace(context, evaluation=winning))
    assert explanation.recommendations == ()
    assert "Nothing needs to change" in explanation.markdown
    assert "toward the top-left of the map" in explanation.markdown


def test_right_but_too_weak_directions_still_ask_to_keep_away() -> None:
    """Issue 5: the monster's direction reads right, yet the agent is caught in 41% of games."""
    context = make_context(ALL_RIGHT)  # eaten in 41% of games, holes in 20%
    explanation = OfflineExplainer().explain(context)
    wanted = {rec.feature: rec for rec in explanation.recommendations}
    assert wanted["distance_to_monster"].change == "farther"
    assert "caught by the monster in 41 of 100 games" in wanted["distance_to_monster"].advice
    assert wanted["distance_to_hole"].change == "farther"
    assert "fell into a hole in 20 of 100 games" in wanted["distance_to_hole"].advice
    assert explanation.checks == ()


@pytest.mark.parametrize("slip", [0.0, 0.1, 0.2])
def test_hole_advice_speaks_of_slips_only_on_slippery_ice(slip: float) -> None:
    """On ice that does not slip, the reason for keeping clear of holes must not be a slip;
    on the 4x4 map every route passes next to a hole, so the advice is to step past holes,
    never into one, not to keep a cell away from them."""
    context = replace(make_context(ALL_RIGHT), world=world(slip))  # holes in 20% of games
    hole = next(
        rec
        for rec in OfflineExplainer().explain(context).recommendations
        if rec.feature == "distance_to_hole"
    )
    assert hole.change == "farther" and "step past the holes" in hole.advice
    assert "never into one" in hole.advice and "keeps a cell" not in hole.advice
    assert ("slip" in hole.advice) == (slip > 0), hole.advice


@pytest.mark.parametrize(
    ("rows", "route"),
    [
        (("SFFF", "FHFH", "FFFH", "HFFG"), "none"),  # the 4x4 map: the goal's sides too
        (("SFFFFF", "FFFFFF", "HFHFFF", "FFFFFF", "FFFFFH", "FFFFFG"), "clear_longer"),
        (("SFFFF", "FFFFF", "HFFFF", "FFFFF", "FFFFG"), "clear_shortest"),
    ],
)
def test_hole_advice_is_worded_from_the_maps_geometry(rows: tuple[str, ...], route: str) -> None:
    """Keep a cell away where a shortest route allows it; else step past, never into one."""
    from engine.explanation.map_advice import advice_for_route, route_of
    from engine.world.maps import WorldMap

    assert route_of(WorldMap("test", rows, track=(1,))) == route
    words = {
        "none": "Every way to the goal passes next to a hole",
        "clear_longer": "step past the holes, never into one",
        "clear_shortest": "keeps a cell between you and the holes",
    }
    assert words[route] in advice_for_route(route, slippery=False)
    assert "slip" in advice_for_route(route, slippery=True)


def test_offline_is_the_default_and_deterministic() -> None:
    explainer = make_explainer()
    assert explainer.backend == "offline"
    assert explainer.explain(make_context()) == explainer.explain(make_context())


def test_cancel_raises_cancelled() -> None:
    with pytest.raises(Cancelled):
        OfflineExplainer().explain(make_context(), should_stop=lambda: True)


def test_catalogue_matches_engine_features() -> None:
    features = pytest.importorskip("engine.features")
    catalogue = feature_catalogue()
    assert catalogue.names == tuple(features.FEATURE_NAMES) == NAMES
    assert dict(catalogue.intent) == INTENT
