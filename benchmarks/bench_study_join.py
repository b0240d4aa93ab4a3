"""`study join` to the first game: a fresh process opens the study, the participant's code is
entered, the consent agreed, and the first game is on screen (its session made on the way).

Target (issue 22): ≤ 1 s warm: the program's own time, launch to the code screen's first
frame, plus Enter on the code to the consent and Enter on the consent to the first game
drawn; not the person's reading and typing (the code is put in its field; the steps start
once the app's warm-up import of the training stack is over, as it is while anyone types).
Warm: the best of a few launches after one that warms the caches. The app runs headless and
is driven from a 2 ms timer (no test pilot: its waits for idle would be most of the time).
The baseline in the same run is the ordinary app's way to a first game (a fresh process,
then n, Enter: a new session with the defaults), so the ratio says what the door adds (the
study opened and validated before the first frame, one scrypt, the consent, the session
made in the study) whatever the machine's load. The study has 24 participants.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from benchmarks.timing import print_table, verdict

REPO = Path(__file__).resolve().parents[1]
JOIN_TARGET = 1.0
PARTICIPANTS = 24

COMMON = """
import sys, time
from textual import events

def driver(steps):
    # on_ready: say when the first frame is up, then play `steps` (screen name, action) as
    # fast as the app answers, once the warm-up is over (a person reads and types first).
    def ready(app):
        print("FRAME", time.time(), flush=True)
        state = {"step": 0, "start": None}

        def tick():
            if any(not w.is_finished for w in app.workers) and state["start"] is None:
                return  # the warm-up import: over while a person types
            name = type(app.screen).__name__
            if state["step"] < len(steps) and name == steps[state["step"]][0]:
                if state["start"] is None:
                    state["start"] = time.perf_counter()
                steps[state["step"]][1](app)
                state["step"] += 1
            elif state["step"] == len(steps) and name == FIRST_GAME:
                state["step"] += 1
                def drawn():
                    print("STEPS", time.perf_counter() - state["start"], flush=True)
                    app.exit()
                app.call_after_refresh(drawn)

        app.set_interval(0.002, tick)
    return ready

def enter(app):
    app.post_message(events.Key("enter", "\\r"))
"""

JOIN = (
    COMMON
    + """
from pathlib import Path
from wumpus_tui.study_door import make_door_app
FIRST_GAME = "StudyDemonstrationScreen"

def code(app):
    # The code as a person leaves it in the field (the typing is theirs), then Enter.
    app.screen.query_one("#code").value = sys.argv[2]
    enter(app)

steps = [("StudyCodeScreen", code), ("StudyConsentScreen", enter)]
make_door_app(Path(sys.argv[1]), on_ready=driver(steps)).run(headless=True, size=(80, 24))
"""
)

ORDINARY = (
    COMMON
    + """
from wumpus_tui.factory import make_app
FIRST_GAME = "DemonstrationScreen"

def new(app):
    app.post_message(events.Key("n", "n"))

steps = [("HomeScreen", new), ("NewSessionScreen", enter)]
make_app(sys.argv[1], examples_dir=None, on_ready=driver(steps)).run(headless=True, size=(80, 24))
"""
)


def _launch(code: str, *args: str) -> float:
    """The program's seconds to the first game: launch to the first frame, plus the keyed
    steps after it (the person's typing left out)."""
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    start = time.time()
    out = subprocess.run(
        [sys.executable, "-c", code, *args], capture_output=True, text=True, env=env, check=True
    ).stdout
    values = dict(line.split()[:2] for line in out.splitlines() if line[:5] in ("FRAME", "STEPS"))
    if set(values) != {"FRAME", "STEPS"}:
        raise RuntimeError(f"no FRAME and STEPS lines: {out!r}")
    return float(values["FRAME"]) - start + float(values["STEPS"])


def _study(folder: Path) -> str:
    """A study of `PARTICIPANTS` in `folder`; the last participant's code (all are tried)."""
    from engine.study import Study, StudySettings

    study = Study.create(folder, StudySettings(title="Benchmark study"))
    added = study.add_participants(PARTICIPANTS)
    return added[-1].code


def measure(runs: int = 3) -> tuple[float, float]:
    """Best seconds to the first game through the door (a fresh copy of the study each
    time: the session is made on the way) and through the ordinary app, after a warm-up."""
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        code = _study(root / "template")
        door: list[float] = []
        ordinary: list[float] = []
        for run in range(runs + 1):  # the first launch of each warms the caches
            folder = root / f"study-{run}"
            shutil.copytree(root / "template", folder)
            door.append(_launch(JOIN, str(folder), code))
            sessions = root / f"sessions-{run}"
            sessions.mkdir()
            ordinary.append(_launch(ORDINARY, str(sessions)))
        return min(door[1:]), min(ordinary[1:])


def check_cost(repeats: int = 5) -> float:
    """Seconds of one right code's check against `PARTICIPANTS` participants (the scrypts,
    the shared count under the lock): what the thread worker takes off the event loop."""
    from engine.study import Study

    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "study"
        code = _study(folder)
        study = Study.open(folder)
        best = float("inf")
        for _ in range(repeats):
            start = time.perf_counter()
            study.check_code(code)
            best = min(best, time.perf_counter() - start)
        return best


def main() -> None:
    """Print the door's time to the first game against the ordinary app's."""
    door, ordinary = measure()
    check = check_cost()
    rows = [
        (
            "study join → first game (s)",
            door,
            f"≤ {JOIN_TARGET}",
            door / ordinary,
            verdict(door <= JOIN_TARGET),
        ),
        ("  ordinary app n, Enter → first game (s)", ordinary, "", 1.0, "baseline"),
        (
            f"  code check, {PARTICIPANTS} participants (s)",
            check,
            "",
            check / door,
            "share of the door",
        ),
    ]
    print_table("study join", ("measure", "value", "target", "ratio", "verdict"), rows)


if __name__ == "__main__":
    main()
