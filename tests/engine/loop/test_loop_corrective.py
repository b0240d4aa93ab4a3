"""The corrective simulated demonstrator (DESIGN §13): the belief changes per the table."""

from __future__ import annotations

import numpy as np
import pytest
from loop_helpers import naive_session

from engine.attribution.types import FeatureSummary
from engine.explanation.types import Explanation, Recommendation
from engine.loop.corrective import (
    CARELESS_RATE,
    HOLE_FEAR_REWARD,
    HOLE_IGNORE_REWARD,
    CorrectiveDemonstrator,
    apply_recommendation,
    apply_recommendations,
    paper_rule_recommendations,
    recommendations_for,
)
from engine.loop.pipeline import RoundOptions, run_round
from engine.planning import NAIVE, Belief
from engine.session import RoundRecord

TABLE = [
    ("distance_to_monster", "farther", Belief(monster="avoid")),
    ("distance_to_monster", "closer", Belief(monster="seek")),
    ("distance_to_hole", "farther", Belief(monster="ignore", hole_reward=HOLE_FEAR_REWARD)),
    ("distance_to_hole", "closer", Belief(monster="ignore", hole_reward=HOLE_IGNORE_REWARD)),
    ("distance_to_goal", "farther", Belief(monster="ignore", random_action_rate=CARELESS_RATE)),
    ("distance_to_goal", "closer", NAIVE),
    ("agent_location", "farther", NAIVE),
    ("monster_location", "closer", NAIVE),
    ("distance_to_monster", "more_weight", NAIVE),
    ("distance_to_hole", "less_weight", NAIVE),
]


@pytest.mark.parametrize(("feature", "change", "expected"), TABLE)
def test_each_recommendation_changes_the_belief_as_the_table_says(
    feature: str, change: str, expected: Belief
) -> None:
    assert apply_recommendation(NAIVE, feature, change) == expected


def test_changes_are_kept_in_later_rounds_and_a_later_one_wins() -> None:
    belief = apply_recommendations(NAIVE, [("distance_to_monster", "farther")])
    belief = apply_recommendations(belief, [("distance_to_hole", "farther")])
    assert belief == Belief(monster="avoid", hole_reward=HOLE_FEAR_REWARD)
    belief = apply_recommendations(belief, [("distance_to_monster", "closer")])
    assert belief == Belief(monster="seek", hole_reward=HOLE_FEAR_REWARD)


def _summary(means: dict[str, float]) -> list[FeatureSummary]:
    return [
        FeatureSummary(name=n, mean=m, std=1.0, mean_abs=1.0, direction=0.5, effect="rises")
        for n, m in means.items()
    ]


def _record(recs: list[tuple[str, str]], means: dict[str, float]) -> RoundRecord:
    explanation = Explanation(
        backend="offline",
        model="test",
        markdown="",
        recommendations=tuple(Recommendation(feature=f, change=c, advice="") for f, c in recs),
    )
    return RoundRecord(index=0, explanation=explanation, shap=_summary(means))


MEANS = {
    "distance_to_goal": 0.3,  # reads "farther": the goal should be closer
    "distance_to_hole": 0.2,  # reads "farther": right
    "monster_location": -1.0,  # a location: no reading
    "distance_to_monster": -0.4,  # reads "closer": the monster should be farther
    "agent_location": 0.1,
}


def test_shap_only_applies_the_paper_rule_to_the_means() -> None:
    recs = paper_rule_recommendations(_summary(MEANS))
    assert [(r.feature, r.change) for r in recs] == [
        ("distance_to_goal", "closer"),
        ("distance_to_monster", "farther"),
    ]


def test_each_condition_reads_its_own_feedback() -> None:
    record = _record([("distance_to_hole", "farther")], MEANS)
    demonstrator = CorrectiveDemonstrator()
    explained = demonstrator.after_round("explained", record)
    assert explained.belief == Belief(monster="ignore", hole_reward=HOLE_FEAR_REWARD)
    assert demonstrator.after_round("shap-only", record).belief == Belief(monster="avoid")
    assert demonstrator.after_round("none", record).belief == NAIVE
    assert recommendations_for("none", record) == ()
    assert demonstrator.belief == NAIVE  # frozen: after_round returns a new one


def test_demonstrations_follow_the_belief() -> None:
    config = naive_session().world.to_config()
    demos = CorrectiveDemonstrator(Belief(monster="seek")).demonstrate(
        config, 20, 0, round_index=1, first_index=15
    )
    assert [d.id for d in demos[:2]] == ["d015", "d016"]
    assert all(d.round == 1 and d.source == "corrective" for d in demos)
    assert sum(d.outcome == "eaten" for d in demos) >= 15


def _next_round_after(change: str, seed: int) -> tuple[float, float]:
    """Win rate and mean return of round 1 after `distance_to_monster: change` (exact)."""
    options = RoundOptions(exact_evaluation=True)
    session = run_round(naive_session(0.0, seed=seed), save=lambda _s: None, options=options)
    session = session.with_round_changes(0, choice="correct")
    belief = apply_recommendation(NAIVE, "distance_to_monster", change)
    new = CorrectiveDemonstrator(belief).demonstrate(
        session.world.to_config(), 5, seed + 1, round_index=1, first_index=15
    )
    session = session.changed(demonstrations=[*session.demonstrations, *new])
    session = run_round(session, save=lambda _s: None, options=options)
    result = session.rounds[1].evaluation
    assert result is not None
    return result.win_rate, result.mean_return


def test_a_wrong_recommendation_makes_the_next_round_worse_than_the_right_one() -> None:
    """distance_to_monster: closer (harmful) against farther, from the same round 0.

    Averaged over seeds 0-2: one round of 5 new + 10 sampled demonstrations is noisy, and the
    claim is about what the advice does on average, not in every draw.
    """
    right = np.mean([_next_round_after("farther", seed) for seed in range(3)], axis=0)
    wrong = np.mean([_next_round_after("closer", seed) for seed in range(3)], axis=0)
    assert wrong[0] < right[0], (wrong, right)  # win rate
    assert wrong[1] < right[1], (wrong, right)  # mean return
