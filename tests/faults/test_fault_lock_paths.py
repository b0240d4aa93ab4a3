"""Issue 7: two processes on one session, and names or ids typed by users.

One process at a time holds a session: the second is told who holds it and writes nothing.
Names and ids (`../../etc/x`, absolute paths, NUL, control characters, very long, unicode)
never name a file outside the sessions folder.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from fault_helpers import REPO, Cases, assert_unchanged, cli_env, sample_session, snapshot
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from engine.session import SessionError, SessionLockedError, SessionStore, check_session_id

# Opens the session; if refused prints the message and exits 3. Otherwise says "locked",
# waits for a line on stdin, then saves 5 demonstrations tagged with its name.
WRITER = """
import sys
from engine.session import SessionLockedError, SessionStore
from engine.simulation import simulate_demonstrations

folder, session_id, tag = sys.argv[1:4]
try:
    handle = SessionStore(folder).open(session_id)
except SessionLockedError as error:
    print("refused", error, flush=True)
    sys.exit(3)
print("locked", flush=True)
sys.stdin.readline()
config = handle.session.world.to_config()
for k in range(5):
    n = len(handle.session.demonstrations)
    [demo] = simulate_demonstrations(config, "naive", 1, k, first_index=n)
    handle.session = handle.session.changed(demonstrations=[*handle.session.demonstrations, demo])
    handle.session = handle.session.changed(name=f"writer {tag} {k}")
    handle.save()
handle.close()
"""


def test_second_process_is_refused_and_nothing_interleaves(tmp_path: Path) -> None:
    folder = tmp_path / "sessions"
    session = sample_session()
    SessionStore(folder).save(session)
    writers = {
        tag: subprocess.Popen(
            [sys.executable, "-c", WRITER, str(folder), session.id, tag],
            cwd=REPO,
            env=cli_env(),
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for tag in ("A", "B")
    }
    first = {tag: child.stdout.readline().strip() for tag, child in writers.items()}
    [winner] = [tag for tag, line in first.items() if line == "locked"]
    [loser] = [tag for tag, line in first.items() if line.startswith("refused")]
    assert writers[loser].wait(timeout=30) == 3
    pid = writers[winner].pid
    assert (
        f"Session {session.id} is open in another window or process (pid {pid})" in (first[loser])
    )
    with_lock = SessionStore(folder)
    try:
        with_lock.open(session.id)
    except SessionLockedError as error:
        assert f"(pid {pid})" in str(error)
    else:
        raise AssertionError("opened a session another process holds")
    _out, err = writers[winner].communicate("go\n", timeout=60)
    assert writers[winner].returncode == 0, err
    for child in writers.values():
        child.stdout.close()
        child.stderr.close()
    saved = SessionStore(folder).load(session.id)
    assert saved.name == f"writer {winner} 4"
    assert len(saved.demonstrations) == len(session.demonstrations) + 5
    with SessionStore(folder).open(session.id):  # released at exit
        pass


NASTY = [
    "../../etc/x",
    "/etc/passwd",
    "..",
    ".",
    "",
    "a/b",
    "a\\b",
    "~root",
    "a\x00b",
    "\x00",
    "\x1b[2J",
    "x" * 5000,
    "ünïcødé",
    "CON",
    "-rf",
    ".hidden",
    "id.json",
    "a\nb",
]


def _names() -> st.SearchStrategy[str]:
    return st.one_of(st.sampled_from(NASTY), st.text(max_size=300))


def test_typed_names_and_ids_stay_in_the_folder(tmp_path: Path, cases: Cases) -> None:
    folder = tmp_path / "a" / "b" / "sessions"
    store = SessionStore(folder)
    before = snapshot(tmp_path)

    @settings(
        max_examples=cases(80, 2000),
        deadline=None,
        suppress_health_check=[HealthCheck.function_scoped_fixture],
    )
    @given(_names())
    def check(text: str) -> None:
        with store.create(text) as handle:  # a name: always usable, never a path
            assert handle.path.parent == folder
            assert "\x00" not in handle.session.name
        for action in (store.load, store.open, store.path_for, check_session_id):
            try:
                result = action(text)
            except SessionError:
                continue
            check_session_id(text)  # only well-formed ids get this far
            path = getattr(result, "path", result)
            if isinstance(path, Path):
                assert path.parent == folder
            if hasattr(result, "close"):
                result.close()

    check()
    outside = {k: v for k, v in snapshot(tmp_path).items() if not k.startswith("a/b/sessions")}
    assert_unchanged(
        {k: v for k, v in before.items() if k not in ("a", "a/b")},
        {k: v for k, v in outside.items() if k not in ("a", "a/b")},
        allow_new_locks=False,
    )
    assert all(p.parent == folder for p in folder.rglob("*"))
