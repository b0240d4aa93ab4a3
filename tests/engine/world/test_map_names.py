"""One map-name rule (issue 15): a session file loads a map name exactly when the world builds it.

The rule is `engine.world.map_names.parse_map_name`; session files (`WorldSettings`) used to
accept any "RxC" and then fail when the world was built ("3x7").
"""

from __future__ import annotations

import json

import pytest

from engine.session.codec import decode_session
from engine.session.errors import SessionError
from engine.session.models import Session, WorldSettings, map_cell_count
from engine.world import WorldConfig
from engine.world.map_names import MAX_GENERATED_SIZE, MIN_GENERATED_SIZE, parse_map_name

ACCEPTED = ["4x4", "8x8"] + [f"{n}x{n}" for n in range(MIN_GENERATED_SIZE, MAX_GENERATED_SIZE + 1)]
REFUSED = ["3x7", "4x5", "5x7", "3x3", "1x1", "65x65", "999x999", "05x05", "٥x٥", "4X4", ""]
REFUSED += [" 4x4", "4x4\n", "big", "x", "4x"]


@pytest.mark.parametrize("name", ACCEPTED)
def test_every_name_the_world_accepts_loads(name: str) -> None:
    world_map = WorldConfig(map_name=name).world_map
    settings = WorldSettings(map_name=name)
    assert parse_map_name(name) == (world_map.nrow, world_map.ncol)
    assert settings.ncells == map_cell_count(name) == world_map.ncells
    assert settings.to_config().world_map == world_map


@pytest.mark.parametrize("name", REFUSED)
def test_a_name_the_world_refuses_is_refused_at_load_with_a_clear_message(name: str) -> None:
    message = f"unknown map name {name!r}: use '4x4', '8x8', or 'NxN'"
    with pytest.raises(ValueError, match="unknown map name") as world:
        WorldConfig(map_name=name)
    assert message in str(world.value)
    with pytest.raises(ValueError, match="unknown map name") as load:
        WorldSettings(map_name=name)
    assert message in str(load.value)
    with pytest.raises(ValueError, match="unknown map name"):
        map_cell_count(name)


def test_a_session_file_naming_3x7_is_one_session_error_naming_the_field() -> None:
    raw = json.loads(Session(id="s-1", name="s").to_json_bytes())
    raw["world"]["map_name"] = "3x7"
    with pytest.raises(SessionError) as info:
        decode_session(json.dumps(raw).encode(), "x.json")
    assert info.value.field is not None and info.value.field.startswith("world")
    assert "unknown map name '3x7'" in str(info.value)


def test_a_name_that_is_not_text_is_refused() -> None:
    with pytest.raises(ValueError, match="unknown map name 44"):
        parse_map_name(44)
