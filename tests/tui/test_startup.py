"""Start-up and shutdown in a real process: the first frame imports no torch or shap, and a
SIGHUP (an SSH connection dropping) saves the session and exits cleanly."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

from engine.session import SessionLock, SessionStore
from tests.tui.conftest import saved_session

REPO = Path(__file__).resolve().parents[2]

FIRST_FRAME = textwrap.dedent(
    """
    import sys
    from wumpus_tui.factory import make_app, EXAMPLES_DIR

    def ready(app):
        heavy = [name for name in ("torch", "shap", "google.genai", "openai", "matplotlib")
                 if name in sys.modules]
        print("HEAVY", ",".join(heavy), flush=True)
        app.exit()

    make_app(sys.argv[1], examples_dir=EXAMPLES_DIR, on_ready=ready).run(headless=True)
    """
)

HANGUP = textwrap.dedent(
    """
    import sys
    from wumpus_tui.factory import make_app

    def ready(app):
        app.replace_session(app.session.changed(name="changed before the hangup"))
        print("READY", flush=True)

    app = make_app(sys.argv[1], examples_dir=None, session=sys.argv[2], handle_signals=True,
                   on_ready=ready)
    app.run(headless=True)
    print("EXIT", app.return_code, flush=True)
    """
)


def run_python(code: str, *args: str, **popen: object) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    return subprocess.Popen(
        [sys.executable, "-c", code, *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
        env=env,
        cwd=REPO,
        **popen,
    )


def test_first_frame_imports_no_torch_or_shap(sessions_dir: Path) -> None:
    saved_session(sessions_dir, "Alice", rounds=1)  # a listed session with a round
    process = run_python(FIRST_FRAME, str(sessions_dir))
    out, _ = process.communicate(timeout=60)
    assert process.returncode == 0
    line = next(x for x in out.splitlines() if x.startswith("HEAVY"))
    assert line.strip() == "HEAVY", f"heavy modules imported before the first frame: {line}"


def test_sighup_saves_and_exits(sessions_dir: Path) -> None:
    session = saved_session(sessions_dir, "Alice", demonstrations=3)
    process = run_python(HANGUP, str(sessions_dir), session.id)
    assert process.stdout is not None
    for line in process.stdout:
        if line.startswith("READY"):
            break
    process.send_signal(signal.SIGHUP)
    out, _ = process.communicate(timeout=30)
    assert "EXIT 129" in out  # 128 + SIGHUP (issue 13)
    saved = SessionStore(sessions_dir).load(session.id)
    assert saved.name == "changed before the hangup"
    assert len(saved.demonstrations) == 3
    with SessionLock(sessions_dir / f"{session.id}.json"):
        pass  # the lock was released
