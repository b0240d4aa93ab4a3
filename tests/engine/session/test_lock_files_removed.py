"""A headless run removes its lock files when it is done (issue 24), without ever letting two
processes think they hold one session; and a path given as a string is told to be a Path."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from engine.session import SessionStore
from engine.session.errors import SessionError, SessionLockedError
from engine.session.lock import SessionLock, lock_path
from engine.session.locked_save import LockedSaver

EXAMPLE = Path(__file__).resolve().parents[3] / "sessions" / "example-slip-0.json"


def test_the_experiment_leaves_no_lock_files(tmp_path: Path) -> None:
    from engine.loop.experiment import ExperimentSettings, run_experiment

    settings = ExperimentSettings(
        slips=(0.0,), seeds=(0, 1), rounds=0, episodes=20, sessions_dir=tmp_path
    )
    run_experiment(settings)
    names = sorted(path.name for path in tmp_path.iterdir())
    assert len([n for n in names if n.endswith(".json")]) == 2
    assert not [n for n in names if not n.endswith(".json")], names


def test_a_closed_saver_removes_its_lock_file_and_the_session_opens(tmp_path: Path) -> None:
    store = SessionStore(tmp_path)
    session = store.new_session("Sim")
    saver = LockedSaver(store)
    path = saver(session)
    assert lock_path(path).exists()
    saver.close()
    assert not lock_path(path).exists()
    with store.open(session.id) as handle:  # the app's lock: its file stays while open
        assert handle.session.id == session.id
        assert lock_path(path).exists()


def test_a_lock_file_removed_under_a_waiting_process_is_not_held_twice(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    session_path = tmp_path / "s.json"
    first = SessionLock(session_path).acquire()
    # Another process opened the lock file, and is about to lock it...
    early = os.open(lock_path(session_path), os.O_RDWR)
    # ...when the holder, done, removes it and lets go; a third process takes the new file.
    first.release(remove=True)
    third = SessionLock(session_path).acquire()
    opens = iter([early])
    waiting = SessionLock(session_path)
    real_open = waiting._open
    monkeypatch.setattr(waiting, "_open", lambda: next(opens, None) or real_open())
    # The old file's lock is free, but it is no longer the lock: the new one is held.
    with pytest.raises(SessionLockedError):
        waiting.acquire()
    assert not waiting.held
    third.release(remove=True)
    assert not lock_path(session_path).exists()
    assert SessionLock(session_path).acquire().held


def test_a_path_given_as_text_is_told_to_be_a_path(tmp_path: Path) -> None:
    store = SessionStore(tmp_path)
    with pytest.raises(SessionError, match=r"pass a Path: store\.load\(Path\("):
        store.load(str(EXAMPLE))
    with pytest.raises(SessionError, match="pass a Path"):
        store.open(str(EXAMPLE))
    assert store.load(EXAMPLE).id == "example-slip-0"
    with pytest.raises(SessionError, match="is not a session id \\(ids are"):
        store.load("no such id!")
