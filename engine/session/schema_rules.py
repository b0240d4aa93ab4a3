"""The loader's rules that a JSON Schema can say, added to the schema pydantic generates.

Pydantic's schema gives the types, but the loader refuses far more: a version it does not
know, a map name the world cannot build, a monster start off the track, a cell outside the
map, a policy of the wrong shape. A researcher's validator (jsonschema, ajv, R's jsonvalidate)
must refuse those too, so each is written here once, from the same constants the loader
uses (the map names rule, the maps' tracks, the questions, the features, the learner's
ranges); what needs more than a schema can say is listed in `LOADER_ONLY`, which the
schema's description repeats. Pure data in, data out: `tighten(schema)` returns a new dict.
"""

from __future__ import annotations

import copy
from functools import cache
from typing import Any

from engine.features import FEATURE_NAMES
from engine.session.models import INTERVIEW_QUESTIONS, MAX_STEPS_LIMIT, SCHEMA_VERSION
from engine.world.map_names import FIXED_MAPS, MAX_GENERATED_SIZE, MIN_GENERATED_SIZE

LOADER_ONLY: tuple[str, ...] = (
    "a game has at most world.max_steps steps (the schema caps every game at "
    f"{MAX_STEPS_LIMIT}, the largest max_steps)",
    "rounds[i].index is i",
    "demonstration ids are unique, and every id in a round's training_set, sampled_ids and "
    "training_weights names a game of the file (training_weights: one of its training set)",
    "a round's shap lists each feature at most once",
    "shap_values' state_ids, cells and weights have one row per row of values",
    "text is valid Unicode without lone surrogates, and nesting is at most 32 deep",
    "the file is at most 16 MiB",
    "files of an older schema_version are migrated before these rules apply: this schema "
    f"describes version {SCHEMA_VERSION} as written",
)
"""What the loader checks that this schema cannot say (cross-field references, order)."""

_NO_CONTROLS = "^[^\\u0000-\\u001f\\u007f-\\u009f]*$"


def map_names() -> list[str]:
    """Every map name the world builds, in the map-name rule's order ('4x4', '8x8', '5x5'...)."""
    generated = [f"{n}x{n}" for n in range(MIN_GENERATED_SIZE, MAX_GENERATED_SIZE + 1)]
    return [*FIXED_MAPS, *(name for name in generated if name not in FIXED_MAPS)]


@cache
def _map_facts(name: str) -> tuple[int, tuple[int, ...]]:
    """(cells, the monster's track) of a map; a generated map's track does not depend on
    its seed (a plus shape at the middle), so one schema rule holds for every seed."""
    from engine.world.maps import get_world_map

    world_map = get_world_map(name, 0)
    return world_map.ncells, tuple(sorted(world_map.track))


def _when_map(name: str, *, inside_session: bool) -> dict[str, Any]:
    """The `if` of a rule for map `name`; the default map ('4x4') also holds when no name is
    given, any other only when it is named."""
    condition: dict[str, Any] = {"properties": {"map_name": {"const": name}}}
    if name != "4x4":
        condition["required"] = ["map_name"]
    if not inside_session:
        return condition
    outer: dict[str, Any] = {"properties": {"world": condition}}
    if name != "4x4":
        outer["required"] = ["world"]
    return outer


def _cells_rule(ncells: int) -> dict[str, Any]:
    """What a session on a map of `ncells` cells may hold: cells below it, an ncells-square
    policy (`then` of the session-level rule)."""
    cell = {"maximum": ncells - 1}
    square = {"minItems": ncells, "maxItems": ncells}
    return {
        "properties": {
            "demonstrations": {
                "items": {
                    "properties": {
                        "steps": {"items": {"properties": {"agent": cell, "monster": cell}}},
                        "final_agent": cell,
                        "final_monster": cell,
                    }
                }
            },
            "rounds": {
                "items": {
                    "properties": {
                        "policy": {**square, "items": square},
                        "shap_values": {"properties": {"cells": {"items": {"items": cell}}}},
                    }
                }
            },
        }
    }


def _description(schema: dict[str, Any]) -> str:
    only = "".join(f"\n- {rule}" for rule in LOADER_ONLY)
    return (
        f"{schema.get('description', '')}\n\nThis schema refuses what the loader refuses "
        "wherever a schema can say it (versions, map names, the monster's track per map, "
        "cells inside the map, policy shape, ranges). Only the loader checks:" + only
    )


def tighten(schema: dict[str, Any]) -> dict[str, Any]:
    """`schema` (pydantic's, by alias) with the loader's expressible rules added."""
    schema = copy.deepcopy(schema)
    defs = schema["$defs"]
    schema["properties"]["schema_version"].update(minimum=0, maximum=SCHEMA_VERSION)
    schema["properties"]["name"]["pattern"] = _NO_CONTROLS

    world = defs["WorldSettings"]
    world["properties"]["map_name"]["enum"] = map_names()
    world["properties"]["monster_start"]["anyOf"][1]["minimum"] = 0
    world_rules, session_rules = [], []
    for name in map_names():
        ncells, track = _map_facts(name)
        starts = {"anyOf": [{"const": "random"}, {"enum": list(track)}]}
        world_rules.append(
            {
                "if": _when_map(name, inside_session=False),
                "then": {"properties": {"monster_start": starts}},
            }
        )
        session_rules.append(
            {"if": _when_map(name, inside_session=True), "then": _cells_rule(ncells)}
        )
    world["allOf"] = world_rules
    schema["allOf"] = session_rules

    defs["Demonstration"]["properties"]["steps"]["maxItems"] = MAX_STEPS_LIMIT
    policy = defs["RoundRecord"]["properties"]["policy"]["anyOf"][0]
    policy["items"]["items"].update(minimum=0, maximum=3)
    defs["RoundRecord"]["properties"]["training_weights"]["additionalProperties"]["minimum"] = 0
    defs["FeatureSummary"]["properties"]["name"]["enum"] = list(FEATURE_NAMES)
    answers = defs["Interview"]["properties"]["answers"]
    answers["propertyNames"] = {"enum": [key for key, _ in INTERVIEW_QUESTIONS]}

    learner = defs["TrainingSettings"]["properties"]
    for key in ("hidden_size", "max_iterations", "patience"):
        learner[key].setdefault("minimum", 1)
    for key in ("min_iterations", "dense_state_limit", "weight_decay", "reward_spread"):
        learner[key].setdefault("minimum", 0)
    for key in ("tolerance", "progress_interval", "ordinary_bound", "reward_bound"):
        learner[key].setdefault("minimum", 0)
    learner["learning_rate"].setdefault("exclusiveMinimum", 0)

    schema["description"] = _description(schema)
    return schema
