"""The five features as the explainers need them: names, descriptions, intents, grid words.

The one source of truth is `engine.features` (a lower layer); this module adds the words
the explanations use about them.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from engine.attribution.types import Effect
from engine.features import FEATURE_DESCRIPTIONS, FEATURE_INTENT, FEATURE_NAMES

OBJECT_OF = {
    "distance_to_goal": "the goal",
    "distance_to_hole": "the nearest hole",
    "distance_to_monster": "the monster",
}
"""What each distance feature measures the distance to, in plain words."""

LOCATION_SUBJECT = {"agent_location": "the agent", "monster_location": "the monster"}
"""Whose place on the map each location feature describes."""


@dataclass(frozen=True)
class FeatureCatalogue:
    """Names, descriptions and intents of the reward network's input features."""

    names: tuple[str, ...]
    descriptions: Mapping[str, str]
    intent: Mapping[str, Effect | None]

    def description(self, name: str) -> str:
        """The plain-language description of `name` (its name in words if none is known)."""
        return self.descriptions.get(name, plain_name(name))

    def intent_of(self, name: str) -> Effect | None:
        """The direction the task wants for `name` ("falls"/"rises"), or None."""
        return self.intent.get(name)


def feature_catalogue() -> FeatureCatalogue:
    """The catalogue of `engine.features`' names, descriptions and intents."""
    return FeatureCatalogue(tuple(FEATURE_NAMES), dict(FEATURE_DESCRIPTIONS), dict(FEATURE_INTENT))


def plain_name(name: str) -> str:
    """`distance_to_goal` -> `distance to goal`: the feature's name as words."""
    return name.replace("_", " ")


def grid_direction(effect: Effect) -> str:
    """Where on the map a rising or falling location feature points, in grid words.

    Cells are numbered row by row from the top-left, so a higher number is lower down (and,
    within a row, further right): a rising effect favours the bottom-right.
    """
    if effect == "rises":
        return "toward the bottom-right of the map"
    if effect == "falls":
        return "toward the top-left of the map"
    return "anywhere on the map"
