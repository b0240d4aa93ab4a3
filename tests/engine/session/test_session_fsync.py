"""A save flushes the temporary file before the rename and the folder after it (DESIGN §10),
observed through the storage seam and at `os.fsync` itself (issue 13: a save without the
file's fsync survived every session and fault test, which only read files back)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from conftest import make_session

import engine.session.storage as storage_module
from engine.session import SessionStore, Storage
from engine.session.storage import temporary_path


class RecordingStorage(Storage):
    """Plain storage that notes each durable step, in order, with what is on disk then."""

    def __init__(self) -> None:
        self.events: list[tuple[str, str]] = []

    def fsync_file(self, fd: int, path: Path) -> None:
        self.events.append(("fsync_file", path.name))
        super().fsync_file(fd, path)

    def replace(self, source: Path, target: Path) -> None:
        self.events.append(("replace", f"{source.name}->{target.name}"))
        super().replace(source, target)

    def fsync_dir(self, folder: Path) -> None:
        self.events.append(("fsync_dir", folder.name))
        super().fsync_dir(folder)


def test_the_seam_sees_file_fsync_then_rename_then_folder_fsync(tmp_path: Path) -> None:
    storage = RecordingStorage()
    store = SessionStore(tmp_path / "sessions", storage=storage)
    session = make_session(3, rounds=0)
    path = store.save(session)
    tmp = temporary_path(path).name
    assert storage.events == [
        ("fsync_file", tmp),
        ("replace", f"{tmp}->{path.name}"),
        ("fsync_dir", "sessions"),
    ]


def test_the_default_storage_really_calls_os_fsync_on_both(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    synced: list[tuple[str, bool]] = []
    real_fsync = os.fsync

    def recording_fsync(fd: int) -> None:
        target = Path(os.readlink(f"/proc/self/fd/{fd}"))
        synced.append((target.name, target.is_dir()))
        real_fsync(fd)

    monkeypatch.setattr(storage_module.os, "fsync", recording_fsync)
    folder = tmp_path / "sessions"
    store = SessionStore(folder)
    session = make_session(3, rounds=0)
    path = store.save(session)
    assert (temporary_path(path).name, False) in synced  # the file, before its rename
    assert ("sessions", True) in synced  # the folder, after it
    file_at = synced.index((temporary_path(path).name, False))
    assert synced.index(("sessions", True)) > file_at
