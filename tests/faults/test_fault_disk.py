"""Issue 7, the disk: full (ENOSPC), read-only (EROFS), forbidden (EACCES) while saving.

Faults come through the storage seam (root ignores chmod). After every failed save the file on
disk is the last good one, the message says what happened, and once the fault is gone the next
save succeeds with everything the user did in between.
"""

from __future__ import annotations

import errno
from pathlib import Path

import pytest
from fault_helpers import Cases, FaultyStorage, sample_session
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from engine.session import SessionError, SessionSaveError, SessionStore, WorldSettings
from engine.session.storage import temporary_path

OPERATIONS = ("write_new", "chmod", "replace", "fsync_dir")
CODES = {errno.ENOSPC: "disk is full", errno.EROFS: "read-only", errno.EACCES: "Permission"}


@pytest.mark.parametrize("code", list(CODES))
@pytest.mark.parametrize("operation", OPERATIONS)
def test_failed_save_keeps_the_previous_file(tmp_path: Path, operation: str, code: int) -> None:
    storage = FaultyStorage(code=code)
    store = SessionStore(tmp_path / "sessions", storage=storage)
    # The sample's games were played on ice (slip 0.1): a file is checked against its world.
    handle = store.create("Disk fault", world=WorldSettings(slip=0.1))
    handle.session = handle.session.changed(demonstrations=sample_session().demonstrations[:2])
    handle.save()
    before = handle.path.read_bytes()
    handle.session = handle.session.changed(demonstrations=sample_session().demonstrations[:3])
    storage.failing = {operation}
    with pytest.raises(SessionSaveError) as info:
        handle.save()
    message = str(info.value)
    assert CODES[code] in message and "\n" not in message
    if operation != "fsync_dir":  # the rename happened: the new file is in place
        assert handle.path.read_bytes() == before
        assert "earlier work is still in" in message
    assert not temporary_path(handle.path).exists()
    storage.failing = set()
    handle.save()  # the fault is gone: the same store saves
    assert len(SessionStore(store.folder).load(handle.session.id).demonstrations) == 3
    handle.close()


@pytest.mark.parametrize("code", list(CODES))
def test_create_on_a_folder_that_cannot_be_made(tmp_path: Path, code: int) -> None:
    """Regression, issue 7: `create` let a raw OSError from `make_dirs` escape."""
    storage = FaultyStorage({"make_dirs"}, code)
    store = SessionStore(tmp_path / "sessions", storage=storage)
    with pytest.raises(SessionSaveError, match="Could not create the sessions folder"):
        store.create("Nowhere")
    with pytest.raises(SessionSaveError, match="Could not create the sessions folder"):
        store.save(sample_session())
    storage.failing = set()
    store.create("Somewhere").close()


def test_random_fault_schedules_never_lose_a_saved_demonstration(
    tmp_path: Path, cases: Cases
) -> None:
    demos = sample_session(demonstrations=12).demonstrations
    counter = iter(range(10**6))

    @settings(
        max_examples=cases(40, 600),
        deadline=None,
        suppress_health_check=[HealthCheck.function_scoped_fixture],
    )
    @given(
        st.lists(
            st.tuples(
                st.sets(st.sampled_from(OPERATIONS), max_size=2), st.sampled_from(list(CODES))
            ),
            min_size=len(demos),
            max_size=len(demos),
        )
    )
    def check(schedule: list[tuple[set[str], int]]) -> None:
        storage = FaultyStorage()
        store = SessionStore(tmp_path / f"s{next(counter)}", storage=storage)
        with store.create("Schedule", world=WorldSettings(slip=0.1)) as handle:
            on_disk = 0  # demonstrations in the file after the last save that fully succeeded
            for count, (failing, code) in enumerate(schedule, start=1):
                handle.session = handle.session.changed(demonstrations=demos[:count])
                storage.failing, storage.code = failing, code
                try:
                    handle.save()
                    on_disk = count
                except SessionSaveError:
                    if failing == {"fsync_dir"}:
                        on_disk = count  # renamed in place, only the flush failed
                assert not temporary_path(handle.path).exists()
                saved = SessionStore(store.folder).load(handle.session.id)
                assert saved.demonstrations == demos[:on_disk]
            storage.failing = set()
            handle.save()
        assert SessionStore(store.folder).load(handle.session.id).demonstrations == demos

    check()


def test_an_unreadable_file_is_never_overwritten(tmp_path: Path) -> None:
    folder = tmp_path / "sessions"
    session = sample_session()
    path = SessionStore(folder).save(session)
    path.write_bytes(b"{broken")
    with pytest.raises(SessionSaveError, match="cannot be read"):
        SessionStore(folder).save(session)
    assert path.read_bytes() == b"{broken"
    with pytest.raises(SessionError):
        SessionStore(folder).open(session.id)
    assert path.read_bytes() == b"{broken"
