"""Issue 7, the command line: bad and special files through `sessions` and `--session PATH`.

The real `wumpus-tui` runs in a child process. `sessions` must list every good file and name
every bad one; `--session` on a bad path must exit non-zero with one clear line, no traceback,
before any terminal app starts. No file may change (bytes and mtime). EACCES and EIO cannot be
made with chmod as root, so those go through the storage seam with the CLI run in-process.
"""

from __future__ import annotations

import errno
import json
import os
import re
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
from fault_helpers import (
    Cases,
    assert_clean_failure,
    assert_unchanged,
    run_cli,
    sample_bytes,
    sample_session,
    snapshot,
)

from engine.session import SessionStore, Storage
from wumpus_tui.cli import main


def bad_files(folder: Path, outside: Path) -> dict[str, Path]:
    """Write one file of every bad kind into `folder`; returns name → path."""
    data = sample_bytes()
    raw = json.loads(data)
    folder.mkdir(parents=True, exist_ok=True)
    outside.mkdir(parents=True, exist_ok=True)
    made: dict[str, Path] = {}

    def write(name: str, content: bytes) -> None:
        made[name] = folder / name
        made[name].write_bytes(content)

    write("empty.json", b"")
    write("cut.json", data[: len(data) // 2])
    write("binary.json", bytes(range(256)) * 4)
    write("array.json", b"[1, 2, 3]")
    write("newer.json", json.dumps({**raw, "schema_version": 99}).encode())
    write("wrong-type.json", json.dumps({**raw, "world": {"slip": "lots"}}).encode())
    write("huge.json", data.decode().replace('"seed": 0', '"seed": ' + "9" * 5000, 1).encode())
    write("deep.json", b"[" * 100_000 + b"]" * 100_000)
    write("nan.json", json.dumps({**raw, "world": {**raw["world"], "slip": float("nan")}}).encode())
    made["folder.json"] = folder / "folder.json"
    made["folder.json"].mkdir()
    made["loop.json"] = folder / "loop.json"
    os.symlink("loop.json", made["loop.json"])
    made["dangling.json"] = folder / "dangling.json"
    os.symlink(outside / "missing.json", made["dangling.json"])
    (outside / "passwd").write_text("root:x:0:0:root:/root:/bin/bash\n")
    made["outside.json"] = folder / "outside.json"
    os.symlink(outside / "passwd", made["outside.json"])
    made["fifo.json"] = folder / "fifo.json"
    os.mkfifo(made["fifo.json"])
    return made


def test_sessions_lists_good_files_and_names_every_bad_one(tmp_path: Path) -> None:
    folder = tmp_path / "sessions"
    made = bad_files(folder, tmp_path / "outside")
    good = sample_session()
    SessionStore(folder).save(good)
    before = snapshot(tmp_path)
    text = run_cli("sessions", "--sessions-dir", str(folder), timeout=30)
    listed = run_cli("--sessions-dir", str(folder), "sessions", "--json", timeout=30)
    assert_unchanged(before, snapshot(tmp_path), allow_new_locks=False)
    assert text.returncode == 0 and "Traceback" not in text.stderr, text.stderr
    assert good.id in text.stdout
    for name in made:
        assert re.search(rf"^  {re.escape(name)}\n +unreadable: ", text.stdout, re.M), name
    entries = json.loads(listed.stdout)["sessions"]
    assert {e["file"] for e in entries if e["error"]} == set(made)
    assert [e["id"] for e in entries if not e["error"]] == [good.id]


def test_sessions_on_odd_folders(tmp_path: Path) -> None:
    missing = run_cli("sessions", "--sessions-dir", str(tmp_path / "nowhere"))
    assert missing.returncode == 0 and "No sessions in" in missing.stdout
    assert not (tmp_path / "nowhere").exists()
    a_file = tmp_path / "a-file"
    a_file.write_text("not a folder")
    result = run_cli("sessions", "--sessions-dir", str(a_file))
    assert_clean_failure(result)
    assert a_file.read_text() == "not a folder"


def test_session_option_on_bad_paths_fails_before_the_app(tmp_path: Path, cases: Cases) -> None:
    folder = tmp_path / "sessions"
    made = bad_files(folder, tmp_path / "outside")
    kinds = ["cut.json", "newer.json", "huge.json", "folder.json", "loop.json", "fifo.json"]
    references = [str(made[name]) for name in (made if cases.soak else kinds)]
    references += [
        str(tmp_path / "missing.json"),
        "no-such-id-123456",
        "../../etc/passwd",
        str(tmp_path / ("x" * 300 + ".json")),
        "bad\x1b[31mname\x07.json",
        "ünï/cødé.json",
    ]
    before = snapshot(tmp_path)

    def attempt(reference: str) -> tuple[str, object]:
        return reference, run_cli("--sessions-dir", str(folder), "--session", reference)

    with ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(attempt, references))
    for _reference, result in results:
        line = assert_clean_failure(result)  # type: ignore[arg-type]
        assert "\x1b" not in line and "\x07" not in line
    assert_unchanged(before, snapshot(tmp_path), allow_new_locks=False)


def test_session_option_does_not_echo_terminal_controls(tmp_path: Path) -> None:
    """Regression, issue 7: the error line echoed an ESC of the path raw to the terminal."""
    result = run_cli("--sessions-dir", str(tmp_path), "--session", "bad\x1b]0;owned\x07.json")
    assert_clean_failure(result)
    assert "\x1b" not in result.stderr and "\x07" not in result.stderr


def test_sessions_does_not_print_terminal_controls(tmp_path: Path) -> None:
    """Issue 7 regression: a file name with escape sequences is printed escaped."""
    folder = tmp_path / "sessions"
    folder.mkdir()
    (folder / "evil\x1b]0;owned\x07.json").write_text("{}")
    result = run_cli("sessions", "--sessions-dir", str(folder))
    assert result.returncode == 0
    assert "\x1b" not in result.stdout and "\x07" not in result.stdout


def unreadable(code: int):  # -> a replacement for Storage.read_bytes
    """Reading any file fails with `code` (root ignores chmod: the seam fakes it)."""

    def read_bytes(self: Storage, path: Path) -> bytes:
        raise OSError(code, os.strerror(code), str(path))

    return read_bytes


@pytest.mark.parametrize("code", [errno.EACCES, errno.EIO, errno.EPERM])
def test_unreadable_files_through_the_cli(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    code: int,
) -> None:
    folder = tmp_path / "sessions"
    path = SessionStore(folder).save(sample_session())
    before = snapshot(tmp_path)
    monkeypatch.setattr(Storage, "read_bytes", unreadable(code))

    def failing_app(*args: object, **kwargs: object) -> int:
        raise AssertionError("the app started on an unreadable file")

    monkeypatch.setattr("wumpus_tui.factory.run_app", failing_app)
    assert main(["--sessions-dir", str(folder), "--session", str(path)]) == 1
    assert main(["--sessions-dir", str(folder), "--session", path.stem]) == 1
    assert main(["--sessions-dir", str(folder), "sessions"]) == 0
    out, err = capsys.readouterr()
    errors = err.strip().splitlines()
    assert len(errors) == 2 and all(os.strerror(code) in line for line in errors), err
    assert "Traceback" not in err + out
    assert re.search(
        rf"{re.escape(path.name)}\n +unreadable: the file cannot be read \({os.strerror(code)}\)",
        out,
    ), out
    assert_unchanged(before, snapshot(tmp_path), allow_new_locks=False)
