"""The export says how a session was played: whether an ending move asked first, and each
game by the one number the person saw (DESIGN §12)."""

from __future__ import annotations

import json

from conftest import make_session

from engine.session import SessionStore
from engine.session.export import study_tables


def test_the_export_says_whether_an_ending_move_asked_first(store: SessionStore) -> None:
    store.folder.mkdir(parents=True)
    store.save(make_session(15, rounds=1).changed(id="new-000001"))
    old = make_session(15, rounds=1).changed(id="old-000002").model_dump(by_alias=True, mode="json")
    old["schema_version"] = 3  # played before the question existed
    del old["loop"]["confirm_endings"]
    (store.folder / "old-000002.json").write_bytes(json.dumps(old).encode())
    tables = study_tables(store.folder)
    by_session = {row["session_id"]: row["confirm_endings"] for row in tables.rounds}
    assert by_session == {"new-000001": True, "old-000002": False}


def test_each_game_is_exported_with_the_number_people_saw(store: SessionStore) -> None:
    session = make_session(15, rounds=1)
    session = session.with_excluded(session.demonstrations[3].id, True)
    store.folder.mkdir(parents=True)
    store.save(session)
    rows = study_tables(store.folder).demonstrations
    assert [row["game"] for row in rows] == list(range(1, len(session.demonstrations) + 1))
    fifth = rows[4]
    assert session.game_label(fifth["demonstration_id"]) == f"game {fifth['game']}"
