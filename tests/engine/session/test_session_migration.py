"""Older files are migrated on load; files of a newer Wumpus TUI are refused, untouched."""

from __future__ import annotations

import json

import pytest
from conftest import make_session

from engine.session import SCHEMA_VERSION, SessionError, SessionStore, migrate
from engine.stages import Stage


def _version0() -> dict:
    """A prototype (version 0) file: no schema_version, `slip_probability`, "continue"."""
    data = make_session(15, rounds=2).model_dump(by_alias=True)
    del data["schema_version"], data["explainer"], data["loop"]
    data["world"]["slip_probability"] = data["world"].pop("slip")
    data["rounds"][0]["choice"] = "continue"
    data["rounds"][1]["choice"] = "stop"
    return data


def test_version0_file_loads_migrated(store: SessionStore) -> None:
    store.folder.mkdir(parents=True)
    path = store.folder / "old-000001.json"
    raw = json.dumps(_version0()).encode()
    path.write_bytes(raw)
    session = store.load("old-000001")
    assert session.schema_version == SCHEMA_VERSION
    assert session.world.slip == 0.1
    assert session.explainer == "offline"
    assert session.loop.initial_demonstrations == 15
    assert [r.choice for r in session.rounds] == ["correct", "finish"]
    assert path.read_bytes() == raw  # loading never rewrites; the next save writes version 1
    store.save(session)
    assert json.loads(path.read_bytes())["schema_version"] == SCHEMA_VERSION


def test_migrate_does_not_change_its_input() -> None:
    data = _version0()
    before = json.dumps(data, sort_keys=True)
    migrate(data)
    assert json.dumps(data, sort_keys=True) == before


def test_current_version_passes_through() -> None:
    data = make_session(15).model_dump(by_alias=True)
    assert migrate(data) is data


@pytest.mark.parametrize(
    ("version", "words"), [(SCHEMA_VERSION + 1, "newer Wumpus TUI"), (-1, "whole number")]
)
def test_bad_versions(version: int, words: str) -> None:
    with pytest.raises(SessionError, match=words) as info:
        migrate({"schema_version": version}, "/x/s.json")
    assert info.value.field == "schema_version"
    assert "/x/s.json" in str(info.value)


def test_a_version1_file_says_it_was_trained_by_the_paper_learner(store: SessionStore) -> None:
    """Schema 2 (issue 11): an older file was trained with equal weights, nothing excluded."""
    data = make_session(15, rounds=2).model_dump(by_alias=True)
    data["schema_version"] = 1
    del data["loop"]["learner"], data["loop"]["failure_weight"], data["loop"]["recency_weight"]
    for record in data["rounds"]:
        del record["training_weights"]
    for demo in data["demonstrations"]:
        del demo["excluded"]
    store.folder.mkdir(parents=True)
    (store.folder / "v1-000001.json").write_bytes(json.dumps(data).encode())
    session = store.load("v1-000001")
    assert session.schema_version == SCHEMA_VERSION and session.loop.learner == "paper"
    for record in session.rounds:
        assert record.training_weights == dict.fromkeys(record.training_set, 1.0)
    assert not any(d.excluded for d in session.demonstrations)


def test_a_version2_round_gets_typed_settings_and_pipeline_notes(store: SessionStore) -> None:
    """Schema 3 (issue 15): the free-form dict became the learner's settings and the
    pipeline's notes, keyed by the stage names `stages_done` uses; nothing is lost."""
    data = make_session(15, rounds=2).model_dump(by_alias=True, mode="json")
    data["schema_version"] = 2
    settings = {"hidden_size": 32, "learning_rate": 0.01, "reward_bound": 30.0}
    notes = {"train_seed": 7, "iterations": 12, "stage_seconds": {"sample": 0.0, "train": 1.5}}
    for record in data["rounds"]:
        del record["pipeline"]
        record["hyperparameters"] = {**settings, "pipeline": notes}
    data["rounds"][1]["hyperparameters"] = {}  # a round drawn, not yet trained
    store.folder.mkdir(parents=True)
    (store.folder / "v2-000002.json").write_bytes(json.dumps(data).encode())
    session = store.load("v2-000002")
    first, second = session.rounds
    assert first.hyperparameters is not None
    assert (first.hyperparameters.hidden_size, first.hyperparameters.reward_bound) == (32, 30.0)
    # What version 2 did not store, it did not use: no prior, the paper's free-sign reward.
    assert (first.hyperparameters.reward_spread, first.hyperparameters.time_never_pays) == (
        0.0,
        False,
    )
    assert (first.pipeline.train_seed, first.pipeline.iterations) == (7, 12)
    assert first.pipeline.stage_seconds == {Stage.SAMPLE: 0.0, Stage.TRAIN: 1.5}
    assert second.hyperparameters is None and second.pipeline.train_seed is None
    raw = json.loads(store.save(session).read_bytes())
    assert (
        raw["schema_version"] == SCHEMA_VERSION
        and "pipeline" not in raw["rounds"][0]["hyperparameters"]
    )
    assert raw["rounds"][0]["pipeline"]["stage_seconds"] == {"sampled": 0.0, "trained": 1.5}


def test_a_version2_round_with_an_unknown_setting_is_refused_by_name(store: SessionStore) -> None:
    data = make_session(15).model_dump(by_alias=True, mode="json")
    data["schema_version"] = 2
    del data["rounds"][0]["pipeline"]
    data["rounds"][0]["hyperparameters"] = {"hidden_size": 32, "momentum": 0.9}
    store.folder.mkdir(parents=True)
    (store.folder / "odd-000003.json").write_bytes(json.dumps(data).encode())
    with pytest.raises(SessionError, match="momentum"):
        store.load("odd-000003")


def test_a_version3_file_was_played_without_the_confirm_step(store: SessionStore) -> None:
    """Schema 4: a move that would end the game asks first in new sessions; the games of an
    older file were played without that question, and the file says so."""
    data = make_session(15, rounds=1).model_dump(by_alias=True, mode="json")
    data["schema_version"] = 3
    del data["loop"]["confirm_endings"]
    store.folder.mkdir(parents=True)
    (store.folder / "v3-000004.json").write_bytes(json.dumps(data).encode())
    session = store.load("v3-000004")
    assert session.schema_version == SCHEMA_VERSION == 4
    assert session.loop.confirm_endings is False
    raw = json.loads(store.save(session).read_bytes())
    assert raw["loop"]["confirm_endings"] is False


def test_a_version3_file_without_loop_settings_migrates_too() -> None:
    data = make_session(15).model_dump(by_alias=True, mode="json")
    data["schema_version"] = 3
    del data["loop"]
    assert migrate(data)["loop"] == {"confirm_endings": False}


def test_a_new_session_asks_before_an_ending_move(store: SessionStore) -> None:
    assert store.new_session("Alice").loop.confirm_endings is True
