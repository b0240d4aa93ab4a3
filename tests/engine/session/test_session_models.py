"""Session models: the round trip, the documented keys, and the cross-field rules."""

from __future__ import annotations

import json

import pytest
from conftest import full_session, make_demo, make_round, make_session
from pydantic import ValidationError

from engine.session import Session, SessionError, SessionStore, WorldSettings
from engine.session.codec import decode_session
from engine.session.models import map_cell_count


def test_round_trip_save_load_equal(store: SessionStore) -> None:
    session = full_session()
    path = store.save(session)
    assert path == store.folder / "alice-abc123.json"
    assert SessionStore(store.folder).load("alice-abc123") == session


def test_nan_in_a_loss_curve_survives_the_round_trip(store: SessionStore) -> None:
    session = make_session(15)
    session = session.with_round_changes(0, loss_curve=[1.0, float("nan"), float("inf")])
    store.save(session)
    curve = store.load(session.id).rounds[0].loss_curve
    assert curve[0] == 1.0 and curve[1] != curve[1] and curve[2] == float("inf")


def test_file_has_the_documented_keys(store: SessionStore) -> None:
    data = json.loads(store.save(full_session()).read_bytes())
    assert data["schema_version"] == 4
    assert set(data["world"]) >= {"map_name", "slip", "monster_start", "max_steps"}
    assert {"learner", "failure_weight", "recency_weight", "confirm_endings"} <= set(data["loop"])
    demo = data["demonstrations"][0]
    assert {"id", "round", "outcome", "return", "steps", "excluded"} <= set(demo)
    assert set(demo["steps"][0]) >= {
        "agent",
        "monster",
        "intended_action",
        "executed_action",
        "reward",
    }
    record = data["rounds"][0]
    assert {"training_set", "training_weights", "evaluation", "policy", "shap"} <= set(record)
    assert "explanation" in record
    assert set(record["evaluation"]) >= {"mean_return", "win_rate", "eaten_rate", "episodes"}
    assert set(record["shap"][0]) == {"name", "mean", "std", "mean_abs", "direction", "effect"}
    assert {"backend", "model", "markdown", "effects", "recommendations", "checks"} <= set(
        record["explanation"]
    )
    assert set(record["explanation"]["checks"][0]) >= {"kind", "feature", "message"}


def test_every_field_is_documented() -> None:
    from engine.session import models

    for cls in (models.Session, models.RoundRecord, models.WorldSettings, models.LoopSettings):
        for name, info in cls.model_fields.items():
            assert info.description, f"{cls.__name__}.{name} has no docstring"


def test_world_settings_make_a_world_config() -> None:
    cfg = WorldSettings(slip=0.2, monster_start=2, max_steps=50).to_config()
    assert (cfg.map_name, cfg.slip, cfg.monster_start, cfg.max_steps) == ("4x4", 0.2, 2, 50)


def test_map_sizes() -> None:
    assert [map_cell_count(n) for n in ("4x4", "8x8", "16x16")] == [16, 64, 256]
    with pytest.raises(ValueError, match="NxN"):
        map_cell_count("big")


def _error_of(session_data: dict) -> SessionError:
    data = json.dumps(session_data).encode()
    with pytest.raises(SessionError) as info:
        decode_session(data, "/some/where/x.json")
    return info.value


def _data(**changes: object) -> dict:
    data = make_session(15).model_dump(by_alias=True)
    data.update(changes)
    return data


def test_duplicate_demonstration_ids() -> None:
    data = _data()
    data["demonstrations"][3]["id"] = "d001"
    error = _error_of(data)
    assert error.field == "demonstrations[3].id"
    assert "used twice" in str(error) and "/some/where/x.json" in str(error)


def test_training_set_ids_must_exist() -> None:
    data = _data()
    data["rounds"][0]["training_set"][2] = "d999"
    error = _error_of(data)
    assert error.field == "rounds[0].training_set[2]" and "'d999'" in error.problem


@pytest.mark.parametrize(
    ("where", "value", "field", "words"),
    [
        (("demonstrations", 2, "steps", 1, "agent"), 16, "demonstrations[2].steps[1].agent", "16"),
        (("demonstrations", 0, "final_monster"), 99, "demonstrations[0].final_monster", "outside"),
        (("demonstrations", 0, "steps", 0, "intended_action"), 4, None, "less than or equal"),
        (("rounds", 0, "policy", 3, 5), 4, "rounds[0].policy[3][5]", "not 0-3"),
        (("rounds", 0, "policy", 3, 5), -1, "rounds[0].policy[3][5]", "not 0-3"),
        (("rounds", 0, "rating"), 8, "rounds[0].rating", "less than or equal"),
        (("world", "monster_start"), 16, "world", "outside"),
    ],
)
def test_out_of_range_values_name_the_field(where, value, field, words) -> None:
    data = _data()
    target = data
    for key in where[:-1]:
        target = target[key]
    target[where[-1]] = value
    error = _error_of(data)
    if field is not None:
        assert error.field == field
    else:
        assert error.field and error.field.startswith("demonstrations[0].steps[0]")
    assert words in error.problem


def test_policy_shape_must_match_the_map() -> None:
    data = _data()
    data["rounds"][0]["policy"] = [[0] * 16] * 15
    assert "15 rows, expected 16" in _error_of(data).problem
    data["world"]["map_name"] = "8x8"
    data["rounds"][0]["policy"] = [[0] * 64] * 64
    # The policy fits the 8x8 map now; the 4x4 games do not, and the file says which.
    error = _error_of(data)
    assert error.field == "demonstrations[0]" and "monster track" in error.problem, error


def test_cells_of_an_8x8_map_are_allowed() -> None:
    demo = make_demo(0).model_copy(update={"final_agent": 63})
    Session(id="s", name="big", world=WorldSettings(map_name="8x8"), demonstrations=[demo])
    with pytest.raises(ValidationError, match="cell 63 is outside"):
        Session(id="s", name="small", demonstrations=[demo])


def test_rounds_are_numbered_in_order() -> None:
    session = make_session(15)
    data = session.model_dump(by_alias=True)
    data["rounds"].append(make_round(5, ["d000"]).model_dump())
    assert _error_of(data).field == "rounds[1].index"


def test_many_problems_are_counted_not_all_listed() -> None:
    data = _data()
    for demo in data["demonstrations"]:
        demo["final_agent"] = 50
    problem = _error_of(data).problem
    assert "and 10 more problems" in problem


def test_names_and_ids_are_checked() -> None:
    with pytest.raises(ValidationError, match="control characters"):
        Session(id="ok", name="bad\x1b[2J")
    with pytest.raises(ValidationError):
        Session(id="../x", name="fine")


def test_union_alternatives_are_merged_into_one_plain_problem() -> None:
    data = _data()
    data["world"]["monster_start"] = "left"
    error = _error_of(data)
    assert error.field == "world.monster_start"
    assert (
        error.problem
        == "input should be 'random' or input should be a valid integer (found 'left')"
    )


def test_the_builders_games_could_have_been_played() -> None:
    """conftest's games follow the world's rules (issue 13), by the rule a file is read by.

    (Its helpers come from the module's own import: at run time `conftest` in sys.modules may
    be another folder's.)"""
    from engine.demonstration_checks import validate_demonstration
    from engine.world import WorldConfig

    config = WorldConfig(slip=0.1)
    for demo in [make_demo(0), make_demo(1, steps=100), *make_session(15).demonstrations]:
        validate_demonstration(config, demo)
        assert demo.final_agent == config.world_map.goal
