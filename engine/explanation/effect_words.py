"""One vocabulary for what a feature does to the agent (DESIGN §8, "Words and labels").

The chart, the explanation's text and its Details part all name a feature's effect with these
words ("pulls toward the goal", "mixed: no clear pull"), so a person never reads one thing in
the chart and another below it. Why words rather than "rises / falls": for a distance, a
reward that falls as it grows draws the agent toward the thing, and asking a non-expert to
invert a sign in their head is asking them to misread the chart.
"""

from __future__ import annotations

from typing import Literal

from engine.attribution.summary import negligible_reason
from engine.attribution.types import FeatureSummary
from engine.features import FEATURE_INTENT

PULL_WORDS = {
    ("distance_to_goal", "falls"): "pulls toward the goal",
    ("distance_to_goal", "rises"): "pushes away from the goal",
    ("distance_to_hole", "falls"): "pushes toward the hole",
    ("distance_to_hole", "rises"): "keeps away from the hole",
    ("distance_to_monster", "falls"): "pulls toward the monster",
    ("distance_to_monster", "rises"): "keeps clear of the monster",
}
"""What a distance's direction does to the agent: a reward that falls as the distance grows
draws the agent toward the thing."""

LOCATION_WORDS = {
    "agent_location": "which square matters",
    "monster_location": "which square matters",
}
"""A location has no right direction (a cell number has no order that matters)."""

NEGLIGIBLE_WORDS = {
    "mixed": "mixed: no clear pull",
    "unclear": "unclear: too few seen",
    "weak": "weak: hardly counts",
}
"""Why a negligible feature has no direction: its reward rises and falls (mixed), it did not
vary over the visited states (unclear), or it hardly counts (weak)."""

Verdict = Literal["right", "wrong", "none"]


def effect_label(item: FeatureSummary, total: float) -> str:
    """What the feature does to the agent, in the one vocabulary ("pulls toward the goal")."""
    if item.effect == "negligible":
        return NEGLIGIBLE_WORDS[negligible_reason(item.direction, item.mean_abs, total)]
    if item.name in LOCATION_WORDS:
        return LOCATION_WORDS[item.name]
    return PULL_WORDS.get((item.name, item.effect), item.effect)


def verdict(item: FeatureSummary, *, at_best: bool = False) -> Verdict:
    """Whether the effect is right or wrong for the task ("none": no right direction, a
    negligible effect, or an agent at its best, whose play the reward's shape no longer
    changes)."""
    intent = FEATURE_INTENT.get(item.name)
    if at_best or intent is None or item.effect == "negligible":
        return "none"
    return "right" if item.effect == intent else "wrong"
