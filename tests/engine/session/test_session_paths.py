"""Ids made from names, and nothing a user types escaping the sessions folder."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import make_session

from engine.session import SessionError, SessionStore
from engine.session.ids import clean_name, make_session_id, slugify
from engine.session.store import SESSIONS_DIR_ENV, default_sessions_dir


def test_ids_from_names() -> None:
    assert slugify("Älice's 1st try!") == "alice-s-1st-try"
    assert slugify("../../etc/passwd") == "etc-passwd"
    assert slugify("\x00\x1b[2J") == "2j"
    assert slugify("日本") == "session"
    assert len(slugify("x" * 500)) == 40
    first, second = make_session_id("Bob"), make_session_id("Bob")
    assert first.startswith("bob-") and len(first) == 10 and first != second
    assert clean_name("  Bob\x1b[31m \t the\nbuilder ") == "Bob[31m the builder"


@pytest.mark.parametrize(
    "typed",
    [
        "../../etc/x",
        "../x",
        "/etc/passwd",
        "a/b",
        "x" * 101,
        "bad\x00id",
        "bad\nid",
        ".hidden",
        "-dash",
        "",
        "x.json",
        "~root",
    ],
)
def test_typed_ids_never_leave_the_folder(store: SessionStore, typed: str) -> None:
    for action in (store.path_for, store.load, store.open):
        with pytest.raises(SessionError, match="is not a session id"):
            action(typed)
    assert not store.folder.exists()


def test_save_of_a_session_with_a_bad_id_is_impossible(store: SessionStore) -> None:
    session = make_session(3)
    with pytest.raises(ValueError):
        session = session.changed(id="../escape")
    assert not store.folder.exists()


def test_new_sessions_get_fresh_ids_and_are_saved_in_the_folder(store: SessionStore) -> None:
    with store.create("../../etc/x", condition="none") as handle:
        assert handle.path.parent == store.folder
        assert handle.session.name == "../../etc/x"
        assert handle.session.condition == "none"
    assert [e.id for e in store.list()] == [handle.session.id]


def test_an_explicit_path_is_loaded_and_saved_back_where_it_came_from(
    store: SessionStore, tmp_path: Path
) -> None:
    elsewhere = tmp_path / "elsewhere" / "mine.json"
    elsewhere.parent.mkdir()
    elsewhere.write_bytes(make_session(15, session_id="mine-000001").to_json_bytes())
    assert store.resolve(str(elsewhere)) == elsewhere
    with store.open(store.resolve(str(elsewhere))) as handle:
        handle.session = handle.session.changed(name="renamed")
        assert handle.save() == elsewhere
        assert handle.lock.path == elsewhere.with_suffix(".lock")
    session = store.load(elsewhere)
    session = session.changed(name="again")
    assert store.save(session) == elsewhere  # back to its origin, not into the folder
    assert not store.folder.exists()
    assert store.load(elsewhere).name == "again"


def test_resolve_prefers_ids_and_explains_what_is_missing(store: SessionStore) -> None:
    path = store.save(make_session(15))
    assert store.resolve("alice-abc123") == path
    with pytest.raises(SessionError, match="no session 'bob-1' in the folder"):
        store.resolve("bob-1")
    with pytest.raises(SessionError, match="no such session file"):
        store.resolve("../../nowhere/x.json")
    with pytest.raises(SessionError):
        store.resolve("nul\x00byte")


def test_default_folder(monkeypatch, tmp_path: Path) -> None:
    monkeypatch.setenv(SESSIONS_DIR_ENV, str(tmp_path / "mine"))
    assert default_sessions_dir() == tmp_path / "mine"
    assert SessionStore().folder == tmp_path / "mine"
    monkeypatch.delenv(SESSIONS_DIR_ENV)
    assert default_sessions_dir().name == "sessions"
    assert "wumpus-tui" in str(default_sessions_dir())
