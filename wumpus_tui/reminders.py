"""Short reminders of the last round's advice, shown while the user gives corrective games.

The results screen shows the explainer's full advice; the demonstration screen has room for a
line per change only, and a person giving five games after an interruption needs to see what
they were asked to do differently. The lines come from the structured recommendations
(feature and change), not from free text, so an LLM's wording cannot put anything on this
screen that the checks have not seen.
"""

from __future__ import annotations

from collections.abc import Iterable

from engine.explanation.catalogue import OBJECT_OF
from engine.explanation.types import Recommendation

_PHRASES: dict[tuple[str, str], str] = {
    ("distance_to_monster", "farther"): "keep away from the monster: wait or go around",
    ("distance_to_monster", "closer"): "go nearer the monster",
    ("distance_to_hole", "farther"): "keep clear of the holes",
    ("distance_to_hole", "closer"): "go nearer the holes",
    ("distance_to_goal", "closer"): "head for the goal",
    ("distance_to_goal", "farther"): "stay farther from the goal",
}

_THINGS = {**OBJECT_OF, "agent_location": "where you walk", "monster_location": "the monster"}


def reminder_phrase(recommendation: Recommendation) -> str:
    """One recommendation as a short imperative phrase."""
    feature, change = recommendation.feature, recommendation.change
    if (feature, change) in _PHRASES:
        return _PHRASES[(feature, change)]
    thing = _THINGS.get(feature, feature.replace("_", " "))
    if change == "more_weight":
        return f"show more clearly how much {thing} matters"
    if change == "less_weight":
        return f"let {thing} matter less"
    return f"go {change} to {thing}"


def reminder_text(round_index: int, recommendations: Iterable[Recommendation]) -> str:
    """The panel text: what round `round_index` asked for, one bullet per distinct phrase."""
    phrases = list(dict.fromkeys(reminder_phrase(rec) for rec in recommendations))
    if not phrases:
        return ""
    bullets = "\n".join(f"• {phrase[0].upper()}{phrase[1:]}." for phrase in phrases)
    return f"Round {round_index} asked you to:\n{bullets}"
