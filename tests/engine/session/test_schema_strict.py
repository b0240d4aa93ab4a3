"""The published schema is as strict as the loader (issue 24): every file the loader refuses
for a reason a JSON Schema can express, the schema refuses too; what only the loader can
check is said in the schema's description; and what the loader accepts, the schema accepts."""

from __future__ import annotations

import copy
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import jsonschema
import pytest

from engine.session.codec import decode_session
from engine.session.errors import SessionError
from engine.session.schema import published_schema
from engine.session.schema_rules import LOADER_ONLY, map_names
from engine.world.maps import get_world_map

EXAMPLE = Path(__file__).resolve().parents[3] / "sessions" / "example-two-rounds.json"
Edit = Callable[[dict[str, Any]], None]


def _set(path: str, value: Any) -> Edit:
    """An edit that sets the value at a dotted path ('rounds.0.policy.0.0')."""

    def edit(data: dict[str, Any]) -> None:
        *parents, last = path.split(".")
        node: Any = data
        for key in parents:
            node = node[int(key)] if isinstance(node, list) else node[key]
        node[int(last) if isinstance(node, list) else last] = value

    return edit


def _long_game(data: dict[str, Any]) -> None:
    data["world"]["max_steps"] = 10_000
    game = data["demonstrations"][0]
    game["steps"] = [game["steps"][0]] * 10_001


def _fifteen_rows(data: dict[str, Any]) -> None:
    data["rounds"][0]["policy"] = data["rounds"][0]["policy"][:15]


def _short_row(data: dict[str, Any]) -> None:
    data["rounds"][0]["policy"][3] = data["rounds"][0]["policy"][3][:15]


def _eight_by_eight_with_a_4x4_start(data: dict[str, Any]) -> None:
    data.update(demonstrations=[], rounds=[])
    data["world"].update(map_name="8x8", monster_start=2)


def _sixteen_with_a_cell_of_the_4x4_size(data: dict[str, Any]) -> None:
    data["world"].update(map_name="16x16", monster_start=0)
    data.update(demonstrations=[], rounds=[])


BOTH_REFUSE: dict[str, Edit] = {
    "schema_version 99": _set("schema_version", 99),
    "schema_version -1": _set("schema_version", -1),
    "map_name 4x5": _set("world.map_name", "4x5"),
    "map_name 65x65": _set("world.map_name", "65x65"),
    "map_name 05x05": _set("world.map_name", "05x05"),
    "monster_start 0, off the track": _set("world.monster_start", 0),
    "monster_start 99": _set("world.monster_start", 99),
    "monster_start -1": _set("world.monster_start", -1),
    "8x8 with a 4x4 track cell": _eight_by_eight_with_a_4x4_start,
    "16x16 with a start off its track": _sixteen_with_a_cell_of_the_4x4_size,
    "slip 1.5": _set("world.slip", 1.5),
    "max_steps 0": _set("world.max_steps", 0),
    "max_steps 10001": _set("world.max_steps", 10_001),
    "agent cell 99": _set("demonstrations.0.steps.0.agent", 99),
    "monster cell 16": _set("demonstrations.0.steps.1.monster", 16),
    "final_agent 16": _set("demonstrations.0.final_agent", 16),
    "intended action 4": _set("demonstrations.0.steps.0.intended_action", 4),
    "a game of 10001 steps": _long_game,
    "policy of 15 rows": _fifteen_rows,
    "policy row of 15 actions": _short_row,
    "policy action 4": _set("rounds.0.policy.0.0", 4),
    "shap_values cell 16": _set("rounds.0.shap_values.cells.0", [16, 2]),
    "shap name unknown": _set("rounds.0.shap.0.name", "distance_to_wumpus"),
    "training weight -1": _set("rounds.0.training_weights.d000", -1.0),
    "rating 8": _set("rounds.0.rating", 8),
    "hidden_size 0": _set("rounds.0.hyperparameters.hidden_size", 0),
    "learning_rate 0": _set("rounds.0.hyperparameters.learning_rate", 0.0),
    "name with an escape": _set("name", "Ada\x1b[2J"),
    "unknown interview question": _set("interview", {"answers": {"favourite": "x"}}),
    "a stray key": _set("world.speed", 3),
}
"""Files the loader refuses for a reason a schema can say: the schema must refuse them."""

LOADER_ONLY_CASES: dict[str, tuple[Edit, str]] = {
    "a game longer than max_steps": (_set("world.max_steps", 5), "world.max_steps"),
    "rounds out of order": (_set("rounds.0.index", 1), "rounds[i].index"),
    "a duplicate game id": (_set("demonstrations.1.id", "d000"), "unique"),
    "a training set naming no game": (_set("rounds.0.training_set.0", "zzz"), "training_set"),
}
"""Files only the loader can refuse (cross-field rules), with the words the schema's
description uses for them."""


@pytest.fixture(scope="module")
def validator() -> jsonschema.Draft202012Validator:
    return jsonschema.Draft202012Validator(published_schema())


@pytest.fixture(scope="module")
def example() -> dict[str, Any]:
    return json.loads(EXAMPLE.read_text(encoding="utf-8"))


def _edited(example: dict[str, Any], edit: Edit) -> dict[str, Any]:
    data = copy.deepcopy(example)
    edit(data)
    return data


def _loader_refuses(data: dict[str, Any]) -> bool:
    try:
        decode_session(json.dumps(data).encode("utf-8"))
    except SessionError:
        return True
    return False


def test_the_example_is_accepted_by_both(validator, example) -> None:
    assert not _loader_refuses(example)
    assert validator.is_valid(example)


@pytest.mark.parametrize("case", BOTH_REFUSE)
def test_the_schema_refuses_what_the_loader_refuses(validator, example, case: str) -> None:
    data = _edited(example, BOTH_REFUSE[case])
    assert _loader_refuses(data), f"the loader accepts {case}: the case is wrong"
    assert not validator.is_valid(data), f"the schema accepts {case}"


@pytest.mark.parametrize("case", LOADER_ONLY_CASES)
def test_what_only_the_loader_checks_is_said_in_the_description(
    validator, example, case: str
) -> None:
    edit, words = LOADER_ONLY_CASES[case]
    data = _edited(example, edit)
    assert _loader_refuses(data)
    assert validator.is_valid(data), f"the schema refuses {case}: move it to BOTH_REFUSE"
    assert words in published_schema()["description"]
    assert any(words in rule for rule in LOADER_ONLY)


@pytest.mark.parametrize("map_name", ["4x4", "8x8", "5x5", "16x16", "64x64"])
def test_every_track_cell_of_every_map_is_accepted(validator, example, map_name: str) -> None:
    for cell in get_world_map(map_name, 3).track:
        data = _edited(example, _set("world", {"map_name": map_name, "monster_start": cell}))
        data.update(demonstrations=[], rounds=[])
        assert not _loader_refuses(data)
        assert validator.is_valid(data), (map_name, cell)


def test_a_file_without_world_is_the_default_map(validator, example) -> None:
    data = _edited(example, lambda d: d.pop("world"))
    assert not _loader_refuses(data) and validator.is_valid(data)
    data["demonstrations"][0]["final_agent"] = 16
    assert _loader_refuses(data) and not validator.is_valid(data)


def test_the_map_names_are_the_worlds() -> None:
    from engine.world.map_names import parse_map_name

    names = map_names()
    assert len(names) == len(set(names)) == 2 + 59  # 4x4, 8x8, then 5x5 ... 64x64 but 8x8
    for name in names:
        parse_map_name(name)
