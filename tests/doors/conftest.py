"""Fixtures of the remote doors' tests: a study with participants, a real sshd, `study serve`.

Each door's component is the real program, found on this machine; where one is missing the
tests that need it are skipped with the reason (pytest -ra prints it), never silently. Every
fixture checks that no process naming its study folder is left once it is done.
"""

from __future__ import annotations

import json
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

from tests.doors import browser, sshd
from tests.doors.processes import wait_for_no_processes

LEFTOVER_WAIT = 30.0
"""Seconds a door's processes get to end (a dropped app saves first; a cold start imports)."""


@dataclass(frozen=True)
class DoorStudy:
    """A study folder and its participants' codes (id → code as shown, "ABCD-EFGH")."""

    folder: Path
    codes: dict[str, str]

    def games(self, participant_id: str) -> int:
        """Games stored in the participant's session file (0 when it has none yet)."""
        path = self.folder / "sessions" / f"{participant_id}.json"
        if not path.exists():
            return 0
        return len(json.loads(path.read_text(encoding="utf-8"))["demonstrations"])


def make_door_study(folder: Path, participants: int = 4) -> DoorStudy:
    """A study of the default settings in `folder` with `participants`."""
    from engine.study import Study, StudySettings

    study = Study.create(folder, StudySettings(title="Door study", seed=3))
    added = study.add_participants(participants)
    return DoorStudy(folder, {new.participant.id: new.code for new in added})


def assert_no_leftovers(folder: Path) -> None:
    """No process names `folder` (a join, a server, an sshd child) once a test is done."""
    left = wait_for_no_processes(str(folder), LEFTOVER_WAIT)
    assert not left, f"processes left behind: {left}"


@pytest.fixture(scope="module")
def door_study() -> Iterator[DoorStudy]:
    """One study shared by a module's tests (its own temporary folder)."""
    with tempfile.TemporaryDirectory(prefix="door-study-") as work:
        made = make_door_study(Path(work) / "study", participants=6)
        yield made
        assert_no_leftovers(made.folder)


@pytest.fixture(scope="module")
def ssh_server(door_study: DoorStudy) -> Iterator[sshd.Sshd]:
    """A real sshd on 127.0.0.1 serving `door_study` through the README's block."""
    reason = sshd.missing()
    if reason:
        pytest.skip(reason)
    with tempfile.TemporaryDirectory(prefix="door-sshd-") as work:
        server = sshd.Sshd(door_study.folder, Path(work))
        server.start()
        try:
            yield server
        finally:
            server.stop()


@pytest.fixture(scope="module")
def web_server(door_study: DoorStudy) -> Iterator[browser.Served]:
    """`study serve` of `door_study` with a cap of two tabs."""
    reason = browser.missing()
    if reason:
        pytest.skip(reason)
    with tempfile.TemporaryDirectory(prefix="door-serve-") as work:
        served = browser.Served(door_study.folder, Path(work) / "serve.log", max_participants=2)
        try:
            yield served
        finally:
            served.stop()


@pytest.fixture(scope="module")
def driver(web_server: browser.Served) -> Iterator[object]:
    """One headless Chromium for a module's tabs."""
    with browser.chromium() as made:
        yield made
