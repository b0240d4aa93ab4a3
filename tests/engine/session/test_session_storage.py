"""Atomic saves through the storage seam: injected ENOSPC and EACCES, mode 0600, no secrets."""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

import pytest
from conftest import full_session, make_session

from engine.session import SessionSaveError, SessionStore, Storage
from engine.session.storage import temporary_path


class FailingStorage(Storage):
    """Fails one operation with an OSError; `write_new` first writes half the data, like a disk
    that fills up mid-write."""

    def __init__(self, operation: str, code: int) -> None:
        self.operation, self.code = operation, code
        self.calls: list[str] = []

    def _maybe_fail(self, operation: str) -> None:
        self.calls.append(operation)
        if operation == self.operation:
            raise OSError(self.code, os.strerror(self.code))

    def write_new(self, path: Path, data: bytes) -> None:
        if self.operation == "write_new":
            super().write_new(path, data[: len(data) // 2])
        self._maybe_fail("write_new")
        super().write_new(path, data)

    def chmod(self, path: Path, mode: int) -> None:
        self._maybe_fail("chmod")
        super().chmod(path, mode)

    def replace(self, source: Path, target: Path) -> None:
        self._maybe_fail("replace")
        super().replace(source, target)

    def fsync_dir(self, folder: Path) -> None:
        self._maybe_fail("fsync_dir")
        super().fsync_dir(folder)


def _saved_then_failing(tmp_path: Path, operation: str, code: int) -> tuple[SessionStore, Path]:
    folder = tmp_path / "sessions"
    path = SessionStore(folder).save(make_session(15))
    return SessionStore(folder, storage=FailingStorage(operation, code)), path


@pytest.mark.parametrize("operation", ["write_new", "chmod", "replace"])
def test_disk_full_leaves_the_previous_file(tmp_path: Path, operation: str) -> None:
    store, path = _saved_then_failing(tmp_path, operation, errno.ENOSPC)
    before = path.read_bytes()
    store.load(path.stem)
    with pytest.raises(SessionSaveError) as info:
        store.save(full_session())
    message = str(info.value)
    assert message.startswith("The disk is full: ")
    assert f"Your earlier work is still in {path}." in message
    assert path.read_bytes() == before
    assert not temporary_path(path).exists()
    assert os.listdir(path.parent) == [path.name]


@pytest.mark.parametrize("operation", ["write_new", "replace"])
def test_permission_denied_leaves_the_previous_file(tmp_path: Path, operation: str) -> None:
    store, path = _saved_then_failing(tmp_path, operation, errno.EACCES)
    before = path.read_bytes()
    store.load(path.stem)
    with pytest.raises(SessionSaveError, match="Permission denied: could not write in the folder"):
        store.save(full_session())
    assert path.read_bytes() == before
    assert not temporary_path(path).exists()


def test_first_save_failing_says_nothing_was_saved(tmp_path: Path) -> None:
    store = SessionStore(tmp_path, storage=FailingStorage("write_new", errno.ENOSPC))
    with pytest.raises(SessionSaveError, match="Nothing of this session had been saved yet"):
        store.save(make_session(15))
    assert os.listdir(tmp_path) == []


def test_folder_fsync_failure_is_reported(tmp_path: Path) -> None:
    store = SessionStore(tmp_path, storage=FailingStorage("fsync_dir", errno.EIO))
    with pytest.raises(SessionSaveError, match="save again"):
        store.save(make_session(15))


def test_save_order_is_tmp_fsync_rename_dirsync(tmp_path: Path) -> None:
    storage = FailingStorage("none", 0)
    SessionStore(tmp_path, storage=storage).save(make_session(15))
    assert storage.calls == ["write_new", "chmod", "replace", "fsync_dir"]


def test_files_are_readable_by_their_owner_only(store: SessionStore) -> None:
    old_umask = os.umask(0)
    try:
        with store.create("Dora") as handle:
            handle.save()
            assert stat.S_IMODE(handle.path.stat().st_mode) == 0o600
            assert stat.S_IMODE(handle.lock.path.stat().st_mode) == 0o600
    finally:
        os.umask(old_umask)


def test_api_keys_never_enter_the_file(store: SessionStore, monkeypatch) -> None:
    key = "AIzaSy-not-a-real-key-0123456789"
    monkeypatch.setenv("GEMINI_API_KEY", key)
    monkeypatch.setenv("OPENAI_API_KEY", 'sk-also/fake"key')
    session = full_session()
    # An SDK error message that echoed the key, stored as a check of the explanation.
    explanation = session.rounds[0].explanation
    leaked = explanation.checks[0].model_copy(
        update={"message": f"401 for key {key}; as the service logged it: {key.lower()}"}
    )
    session = session.with_round_changes(
        0, explanation=explanation.model_copy(update={"checks": (leaked,)})
    )
    session = session.changed(name='named sk-also/fake"key')
    path = store.save(session)
    data = path.read_bytes()
    assert key.encode() not in data and b"sk-also" not in data
    assert key.lower().encode() not in data  # any letter case
    assert b"[redacted]" in data
    assert store.load(session.id).name == "named [redacted]"


def test_a_symlink_planted_as_the_temporary_file_is_not_written_through(
    store: SessionStore, tmp_path: Path
) -> None:
    """Review finding: the hidden temporary file and the lock are opened with O_NOFOLLOW."""
    session = make_session()
    store.save(session)
    path = store.path_for(session.id)
    before = path.read_bytes()
    victim = tmp_path / "victim.txt"
    victim.write_text("keep me")
    temporary_path(path).symlink_to(victim)
    with pytest.raises(SessionSaveError):
        store.save(session)
    assert victim.read_text() == "keep me"
    assert path.read_bytes() == before


@pytest.mark.parametrize("case", [str.lower, str.upper, str.swapcase, str.title])
def test_plain_redaction_in_any_letter_case(case: object) -> None:
    from engine.session.redaction import REDACTED, redact_plain

    secret = 'sk-Mixed"Case\\Key-123456789'
    text = f"error: key {case(secret)} refused"
    assert redact_plain(text, {"OPENAI_API_KEY": secret}) == f"error: key {REDACTED} refused"


def test_a_closed_session_is_never_written_and_a_save_finishes_before_the_close(
    tmp_path: Path,
) -> None:
    """The App saves a stage's session in a thread (issue 15): closing the session while that
    save runs waits for it, and a save that comes after the close writes nothing."""
    import threading

    store = SessionStore(tmp_path)
    handle = store.create("Closing")
    path = handle.path
    started, release = threading.Event(), threading.Event()
    real_save = store.save

    def slow_save(session, path=None):  # type: ignore[no-untyped-def]
        started.set()
        release.wait(5)
        return real_save(session, path=path)

    store.save = slow_save  # type: ignore[method-assign]
    writer = threading.Thread(target=handle.save, args=(handle.session.changed(name="kept"),))
    writer.start()
    assert started.wait(5)
    closer = threading.Thread(target=handle.close)
    closer.start()
    closer.join(0.2)
    assert closer.is_alive()  # the close waits for the save in progress
    release.set()
    writer.join(5)
    closer.join(5)
    assert handle.closed and SessionStore(tmp_path).load(path).name == "kept"
    before = path.read_bytes()
    with pytest.raises(SessionSaveError, match="closed"):
        handle.save(handle.session.changed(name="too late"))
    assert path.read_bytes() == before
