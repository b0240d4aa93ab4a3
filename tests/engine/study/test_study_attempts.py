"""The wrong-code limit (DESIGN §15): after 5 failures within 10 minutes each try waits,
doubling from 1 s to 60 s; the count is shared by every process of the study."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from engine.study import Study
from engine.study.attempts import MAX_WAIT, WINDOW_SECONDS, required_wait

ROOT = Path(__file__).resolve().parents[3]


def test_the_wait_doubles_from_one_second_to_a_minute() -> None:
    assert required_wait([100.0] * 4, 100.0) == 0.0
    assert required_wait([100.0] * 5, 100.0) == 1.0
    assert required_wait([100.0] * 6, 100.5) == 1.5
    assert required_wait([100.0] * 7, 100.0) == 4.0
    assert required_wait([100.0] * 30, 100.0) == MAX_WAIT
    assert required_wait([100.0] * 30, 100.0 + WINDOW_SECONDS) == 0.0  # forgotten after 10 min
    # A failure stamped in the future (another clock) counts as now, never longer.
    assert required_wait([100.0] * 4 + [5000.0], 100.0) == 1.0


def test_wrong_codes_are_limited_and_a_refused_try_is_not_checked(study: Study) -> None:
    new = study.add_participants(1)[0]
    now = 5000.0
    for _ in range(5):
        assert study.check_code("WXYZ-WXYZ", now=now).wait_seconds == 0
    refused = study.check_code(new.code, now=now + 0.2)  # even the right code waits
    assert refused.participant is None and refused.wait_seconds == pytest.approx(0.8)
    assert "wait 1 second" in refused.message
    assert study.check_code(new.code, now=now + 1.0).participant == new.participant
    # The right code is not a failure; the next wrong one is the sixth: 2 s then.
    assert study.check_code("WXYZ-WXYZ", now=now + 1.0).participant is None
    assert study.check_code("WXYZ-WXYZ", now=now + 2.5).wait_seconds == pytest.approx(0.5)
    # Ten minutes later the count starts again.
    assert study.check_code(new.code, now=now + WINDOW_SECONDS + 2).participant is not None


def test_a_damaged_count_is_never_a_fresh_start(study: Study) -> None:
    (study.folder / "attempts.json").write_text("{ broken")
    # Read as the limit reached just now: the next try waits, as after a fifth failure.
    assert study.check_code("WXYZ-WXYZ", now=10.0).wait_seconds == 1.0
    assert study.check_code("WXYZ-WXYZ", now=11.0).wait_seconds == 0  # checked: a sixth
    assert study.check_code("WXYZ-WXYZ", now=11.5).wait_seconds == pytest.approx(1.5)


WRONG_TRIES = (
    "import sys; from pathlib import Path; from engine.study import Study; "
    "s = Study.open(Path(sys.argv[1])); now = float(sys.argv[2]); "
    "print(','.join(str(s.check_code('WXYZ-WXYZ', now=now).wait_seconds) for _ in range(3)))"
)


def test_the_count_is_shared_by_two_processes(study: Study) -> None:
    new = study.add_participants(2)[0]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    runs = [
        subprocess.Popen(
            [sys.executable, "-c", WRONG_TRIES, str(study.folder), "7000"],
            env=env,
            stdout=subprocess.PIPE,
            text=True,
        )
        for _ in range(2)
    ]
    outputs = [run.communicate(timeout=120)[0].strip() for run in runs]
    waits = [float(w) for out in outputs for w in out.split(",")]
    # Six tries in all at the same moment: five are checked, the sixth must wait 1 s.
    assert sorted(waits) == [0.0] * 5 + [1.0]
    assert len(json.loads((study.folder / "attempts.json").read_text())["failures"]) == 5
    # A third process (another door) sees the same count.
    assert study.check_code(new.code, now=7000.5).wait_seconds == pytest.approx(0.5)
