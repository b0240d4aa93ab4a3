"""Unit tests of the Textual-free workspace: the sessions folder and the one open session.

No terminal: the workspace is the app's one writer, and its rules (a failed save changes
nothing; a replaced session is written by the next save; examples open as copies) hold here.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from engine.session import SessionLock, SessionLockedError, SessionSaveError, SessionStore
from tests.tui.conftest import saved_session
from tests.tui.fakes import FIXED_TIME, FullDisk, fixed_clock
from wumpus_tui.workspace import Workspace


def on_disk(folder: Path, session_id: str):
    """The session as its file holds it."""
    return SessionStore(folder).load(session_id)


def test_create_stamps_the_clock_saves_and_holds_the_lock(sessions_dir: Path) -> None:
    workspace = Workspace(sessions_dir, clock=fixed_clock)
    created = workspace.create("Alice")
    assert created.created_at == FIXED_TIME and workspace.session is created
    assert on_disk(sessions_dir, created.id).created_at == FIXED_TIME
    with pytest.raises(SessionLockedError):
        SessionLock(sessions_dir / f"{created.id}.json").acquire()
    workspace.close()
    assert workspace.session is None
    with SessionLock(sessions_dir / f"{created.id}.json"):
        pass  # released by close


def test_save_writes_and_makes_the_session_the_open_one(sessions_dir: Path) -> None:
    session = saved_session(sessions_dir, demonstrations=2)
    workspace = Workspace(sessions_dir, clock=fixed_clock)
    workspace.open(session.id)
    renamed = session.changed(name="Renamed")
    workspace.save(renamed)
    assert workspace.session is renamed
    assert on_disk(sessions_dir, session.id).name == "Renamed"
    workspace.close()


def test_a_failed_save_changes_nothing(sessions_dir: Path) -> None:
    session = saved_session(sessions_dir, demonstrations=2)
    storage = FullDisk()
    workspace = Workspace(
        sessions_dir, store=SessionStore(sessions_dir, storage=storage), clock=fixed_clock
    )
    before = workspace.open(session.id)
    storage.full = True
    with pytest.raises((SessionSaveError, OSError)):
        workspace.save(before.changed(name="Not on disk"))
    assert workspace.session is before  # nothing to undo
    assert on_disk(sessions_dir, session.id).name == session.name
    workspace.close()


def test_replace_keeps_in_memory_and_the_next_save_writes_it(sessions_dir: Path) -> None:
    session = saved_session(sessions_dir, demonstrations=2)
    workspace = Workspace(sessions_dir, clock=fixed_clock)
    workspace.open(session.id)
    workspace.replace(session.changed(name="Later"))
    assert on_disk(sessions_dir, session.id).name == session.name  # not written yet
    workspace.save()
    assert on_disk(sessions_dir, session.id).name == "Later"
    workspace.close()


def test_opening_another_session_releases_the_first(sessions_dir: Path) -> None:
    first = saved_session(sessions_dir, "First")
    second = saved_session(sessions_dir, "Second")
    workspace = Workspace(sessions_dir, clock=fixed_clock)
    workspace.open(first.id)
    workspace.open(second.id)
    assert workspace.session is not None and workspace.session.id == second.id
    with SessionLock(sessions_dir / f"{first.id}.json"):
        pass
    workspace.close()


def test_an_example_opens_as_a_numbered_copy_and_stays_as_it_was(
    sessions_dir: Path, tmp_path: Path
) -> None:
    examples = tmp_path / "examples"
    examples.mkdir()
    example = saved_session(examples, "Example")
    path = examples / f"{example.id}.json"
    before = path.read_bytes()
    workspace = Workspace(sessions_dir, clock=fixed_clock)
    copies = [workspace.copy_example(path) for _ in range(2)]
    names = [on_disk(sessions_dir, copy.stem).name for copy in copies]
    assert names == ["Example (copy 1)", "Example (copy 2)"]
    assert all(copy.stem != example.id for copy in copies)
    assert path.read_bytes() == before


def test_nothing_open_refuses_to_save(sessions_dir: Path) -> None:
    workspace = Workspace(sessions_dir, clock=fixed_clock)
    with pytest.raises(RuntimeError, match="no session is open"):
        workspace.save()
