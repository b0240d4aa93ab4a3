"""Bad session files: a clear error naming the file, the file untouched, the folder still listed."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from conftest import make_session

from engine.session import SessionError, SessionSaveError, SessionStore
from engine.session.storage import Storage


def _good_bytes() -> bytes:
    return make_session(15).to_json_bytes()


def _with(change) -> bytes:
    data = json.loads(_good_bytes())
    change(data)
    return json.dumps(data).encode()


BAD_FILES = {
    "empty": (b"", "empty"),
    "blank": (b"  \n", "empty"),
    "truncated": (_good_bytes()[:700], "ends too early"),
    "not_json": (b"schema_version = 1\n", "not valid JSON (line 1, column 1"),
    "not_utf8": (b'{"name": "\xff\xfe"}', "not UTF-8"),
    "array": (b"[1, 2, 3]", "holds an array"),
    "number": (b"42", "holds a number"),
    "future": (_with(lambda d: d.update(schema_version=7)), "made by a newer Wumpus TUI"),
    "version_text": (_with(lambda d: d.update(schema_version="1")), "whole number"),
    "wrong_type": (
        _with(lambda d: d["demonstrations"][0].update(steps="many")),
        "demonstrations[0].steps",
    ),
    "missing": (_with(lambda d: d.pop("id")), "id: this field is missing"),
    "unknown_key": (_with(lambda d: d.update(colour="red")), "not part of a session file"),
    "cell": (
        _with(lambda d: d["demonstrations"][1]["steps"][0].update(monster=40)),
        "cell 40 is outside",
    ),
    "action": (
        _with(lambda d: d["demonstrations"][1]["steps"][0].update(executed_action=9)),
        "executed_action",
    ),
    "policy": (_with(lambda d: d["rounds"][0]["policy"][0].__setitem__(0, 5)), "action 5"),
}


@pytest.mark.parametrize("kind", sorted(BAD_FILES))
def test_bad_file_is_reported_untouched_and_the_folder_still_lists(
    store: SessionStore, kind: str
) -> None:
    content, words = BAD_FILES[kind]
    good = make_session(15, session_id="good-000001")
    store.save(good)
    bad = store.folder / f"{kind}.json"
    bad.write_bytes(content)
    os.utime(bad, (1_000_000, 1_000_000))
    before = (bad.read_bytes(), bad.stat().st_mtime_ns)

    with pytest.raises(SessionError) as info:
        store.load(kind)
    message = str(info.value)
    assert str(bad) in message
    assert words in message
    with pytest.raises(SessionError):
        store.open(kind)

    entries = {entry.path.name: entry for entry in store.list()}
    assert entries["good-000001.json"].ok
    assert (
        entries["good-000001.json"].status.describe()
        == "Round 0 trained — results not yet reviewed"
    )
    assert not entries[f"{kind}.json"].ok
    assert entries[f"{kind}.json"].name == f"{kind}.json"
    assert words.split(":")[-1].strip() in entries[f"{kind}.json"].error or kind in (
        "wrong_type",
        "missing",
    )

    # Saving a session whose file is this bad one is refused: it is never overwritten.
    stranger = make_session(15, session_id=kind)
    with pytest.raises(SessionSaveError, match="left as it is"):
        store.save(stranger)
    assert (bad.read_bytes(), bad.stat().st_mtime_ns) == before
    assert not list(store.folder.glob(".*.tmp"))


def test_a_file_holding_another_session_is_not_overwritten(store: SessionStore) -> None:
    path = store.folder / "bob-000001.json"
    store.save(make_session(15, session_id="alice-000001"), path=path)
    fresh = SessionStore(store.folder)
    with pytest.raises(SessionSaveError, match="holds another session"):
        fresh.save(make_session(3, session_id="bob-000001"))
    assert fresh.load("bob-000001").id == "alice-000001"


def test_an_invalid_session_in_memory_is_not_saved(store: SessionStore) -> None:
    session = make_session(15)
    path = store.save(session)
    before = path.read_bytes()
    session.demonstrations.append(session.demonstrations[0])  # a list edit skips validation
    with pytest.raises(SessionSaveError, match="used twice"):
        store.save(session)
    assert path.read_bytes() == before


def test_missing_session_and_unreadable_file(store: SessionStore, tmp_path: Path) -> None:
    with pytest.raises(SessionError, match="no session 'nobody'"):
        store.load("nobody")
    with pytest.raises(SessionError, match="no such file"):
        store.load(tmp_path / "nope.json")
    folder = tmp_path / "dir.json"
    folder.mkdir()
    with pytest.raises(SessionError, match="cannot be read"):
        store.load(folder)


def test_listing_skips_hidden_tmp_and_lock_files(store: SessionStore) -> None:
    with store.create("Carol"):
        pass
    (store.folder / ".carol-aaaaaa.json.tmp").write_bytes(b"{")
    (store.folder / "notes.txt").write_text("x")
    names = [entry.path.name for entry in store.list()]
    assert len(names) == 1 and names[0].startswith("carol-") and names[0].endswith(".json")
    assert SessionStore(store.folder / "missing").list() == []


class _CountingStorage(Storage):
    """Counts file reads, and fails them on demand (EACCES)."""

    def __init__(self) -> None:
        self.reads: list[str] = []
        self.denied: set[str] = set()

    def read_bytes(self, path: Path) -> bytes:
        self.reads.append(path.name)
        if path.name in self.denied:
            raise PermissionError(13, "Permission denied", str(path))
        return super().read_bytes(path)


def test_listing_decodes_only_files_changed_since_the_last_listing(tmp_path: Path) -> None:
    storage = _CountingStorage()
    store = SessionStore(tmp_path, storage=storage)
    for n in range(3):
        store.save(make_session(15, session_id=f"s{n}-000001"))
    (tmp_path / "bad.json").write_bytes(b"[1]")
    first = store.list()
    assert sorted(storage.reads) == [
        "bad.json",
        "s0-000001.json",
        "s1-000001.json",
        "s2-000001.json",
    ]
    storage.reads.clear()
    assert store.list() == first and storage.reads == []  # nothing changed: nothing decoded

    changed = make_session(20, session_id="s1-000001")
    store.save(changed)
    os.utime(tmp_path / "s1-000001.json", ns=(1, 2_000_000_000_000_000_000))  # surely newer
    again = {entry.path.name: entry for entry in store.list()}
    assert storage.reads == ["s1-000001.json"]
    assert again["s1-000001.json"].status.demonstrations_given == 20
    assert not again["bad.json"].ok

    storage.reads.clear()
    storage.denied.add("s0-000001.json")
    os.utime(tmp_path / "s0-000001.json", ns=(1, 2_000_000_000_000_000_001))
    denied = {entry.path.name: entry for entry in store.list()}
    assert "Permission denied" in denied["s0-000001.json"].error
    storage.denied.clear()  # fixed without touching the file: read again, not cached as bad
    assert {e.path.name: e.ok for e in store.list()}["s0-000001.json"]


class _CoarseClock(Storage):
    """A filesystem whose timestamps tick in whole seconds (FAT, HFS+, many network mounts)."""

    def signature(self, path: Path) -> tuple[int, int, int]:
        info = path.stat()
        return info.st_mtime_ns // 10**9 * 10**9, info.st_size, info.st_ino


def test_a_save_within_the_same_clock_tick_is_still_seen(tmp_path: Path) -> None:
    store = SessionStore(tmp_path, storage=_CoarseClock())
    store.save(make_session(3, session_id="s0-000001"))
    assert store.list()[0].status.demonstrations_given == 3
    store.save(make_session(7, session_id="s0-000001"))  # same second, most likely
    assert store.list()[0].status.demonstrations_given == 7
