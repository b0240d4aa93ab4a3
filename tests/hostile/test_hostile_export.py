"""Hostile input against `wumpus-tui export` (issue 25: the export's files, formulas, a big
integer, a folder of unreadable files): one regression test per class."""

from __future__ import annotations

import json
import os
import shutil
import stat
import subprocess
import sys
from pathlib import Path

import pytest

from engine.session import Interview, SessionStore
from engine.session.export import study_tables, write_tables
from engine.session.export_write import ExportError, csv_cell, csv_writer, write_files
from wumpus_tui.cli import main

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "sessions"
FORMULAS = ("=1+1", "+SUM(A1)", "-2+3", "@cmd", "\tx", "=cmd|' /C calc'!A0")


@pytest.fixture
def study(tmp_path: Path) -> Path:
    """The example sessions, one of them answering the interview."""
    folder = tmp_path / "study"
    folder.mkdir()
    for path in EXAMPLES.glob("*.json"):
        shutil.copy(path, folder / path.name)
    store = SessionStore(folder)
    session = store.load(folder / "example-two-rounds.json")
    store.save(session.changed(interview=Interview(answers={"improve": "secret answer"})))
    return folder


def _export(study: Path, out: Path, *extra: str) -> subprocess.CompletedProcess[str]:
    """The real command in a child process, bounded: a FIFO must never make it wait."""
    return subprocess.run(
        [
            *(sys.executable, "-m", "wumpus_tui.cli", "export"),
            *("--sessions-dir", str(study), "--out", str(out), *extra),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=ROOT,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )


def test_a_fifo_named_like_a_table_is_never_waited_on(study: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    (out / "rounds").mkdir(parents=True)
    os.mkfifo(out / "rounds" / "rounds.csv")
    os.mkfifo(out / "rounds" / ".rounds.csv.tmp")
    refused = _export(study, out)
    assert refused.returncode == 1 and "--force" in refused.stderr
    forced = _export(study, out, "--force")
    assert forced.returncode == 0, forced.stderr
    assert stat.S_ISREG(os.lstat(out / "rounds" / "rounds.csv").st_mode)


def test_a_planted_link_is_replaced_never_written_through(study: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    (out / "interview").mkdir(parents=True)
    victim, other = tmp_path / "victim.txt", tmp_path / "other.txt"
    victim.write_text("keep me")
    other.write_text("keep me too")
    (out / "interview" / "interview.csv").symlink_to(victim)
    (out / "interview" / ".interview.csv.tmp").symlink_to(other)
    assert main(["export", "--sessions-dir", str(study), "--out", str(out), "--force"]) == 0
    assert victim.read_text() == "keep me" and other.read_text() == "keep me too"
    written = out / "interview" / "interview.csv"
    assert not written.is_symlink() and "secret answer" in written.read_text()


def test_a_table_folder_that_is_a_link_is_refused(study: Path, tmp_path: Path) -> None:
    out, elsewhere = tmp_path / "out", tmp_path / "elsewhere"
    out.mkdir()
    elsewhere.mkdir()
    (out / "interview").symlink_to(elsewhere, target_is_directory=True)
    with pytest.raises(ExportError, match="is a link"):
        write_tables(study_tables(study), out, force=True)
    assert list(elsewhere.iterdir()) == []


def test_tables_are_owner_only_and_an_export_is_replaced_only_when_asked(
    study: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    assert main(["export", "--sessions-dir", str(study), "--out", str(out)]) == 0
    for path in [out / "schema.json", *out.glob("*/*.csv")]:
        assert stat.S_IMODE(path.stat().st_mode) == 0o600, path
    before = (out / "demonstrations" / "demonstrations.csv").read_bytes()
    (study / "example-slip-0.json").unlink()
    capsys.readouterr()
    assert main(["export", "--sessions-dir", str(study), "--out", str(out)]) == 1
    assert "pass --force" in capsys.readouterr().err
    assert (out / "demonstrations" / "demonstrations.csv").read_bytes() == before
    assert main(["export", "--sessions-dir", str(study), "--out", str(out), "--force"]) == 0
    assert (out / "demonstrations" / "demonstrations.csv").read_bytes() != before


def test_a_write_that_fails_half_way_leaves_the_old_tables_whole(tmp_path: Path) -> None:
    out = tmp_path / "out"
    rows = [{"session_id": f"s{i}", "question": "improve", "answer": "x" * 50} for i in range(9)]
    write_files(out, {"interview/interview.csv": csv_writer("interview", rows)})
    before = (out / "interview" / "interview.csv").read_bytes()
    fsynced: list[int] = []
    real_fsync = os.fsync

    def half(stream) -> None:
        stream.write(b"session_id,condition\ns0,")
        raise OSError(28, "No space left on device")

    def recording_fsync(fd: int) -> None:
        fsynced.append(fd)
        real_fsync(fd)

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(os, "fsync", recording_fsync)
        with pytest.raises(ExportError, match="No space left"):
            write_files(
                out,
                {"interview/interview.csv": csv_writer("interview", rows), "schema.json": half},
                force=True,
            )
        write_files(out, {"interview/interview.csv": csv_writer("interview", rows[:1])}, force=True)
    assert fsynced, "a table is renamed into place only after its bytes are on disk"
    assert sorted(p.name for p in (out / "interview").iterdir()) == ["interview.csv"]
    assert (out / "interview" / "interview.csv").read_bytes() != before  # the good write landed
    with pytest.raises(ExportError):
        write_files(out, {"interview/interview.csv": half}, force=True)
    assert not list((out / "interview").glob(".*"))


def test_formulas_are_neutralised_in_csv_and_exact_in_parquet(study: Path, tmp_path: Path) -> None:
    store = SessionStore(study)
    session = store.load(study / "example-two-rounds.json")
    answers = dict(
        zip(("understood", "helpful", "trust", "effort", "success"), FORMULAS[:5], strict=True)
    )
    session = session.changed(
        name='=HYPERLINK("http://x/?leak="&A2,"x")',
        interview=Interview(answers={**answers, "improve": FORMULAS[5]}),
    )
    store.save(session)
    write_tables(study_tables(study), tmp_path / "c")
    import csv

    with open(tmp_path / "c" / "interview" / "interview.csv", newline="", encoding="utf-8") as f:
        cells = [row["answer"] for row in csv.DictReader(f)]
    assert sorted(cells) == sorted("'" + formula for formula in FORMULAS)
    with open(tmp_path / "c" / "rounds" / "rounds.csv", newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    names = {row["session_name"] for row in rows}
    assert """'=HYPERLINK("http://x/?leak="&A2,"x")""" in names
    path = tmp_path / "c" / "demonstrations" / "demonstrations.csv"
    with open(path, newline="", encoding="utf-8") as f:
        returns = [row["return"] for row in csv.DictReader(f)]
    assert any(cell.startswith("-") for cell in returns)  # numbers stay numbers
    assert all(float(cell) == float(cell) for cell in returns)
    pq = pytest.importorskip("pyarrow.parquet")
    write_tables(study_tables(study), tmp_path / "p", "parquet")
    exact = pq.read_table(tmp_path / "p" / "interview").column("answer").to_pylist()
    assert sorted(exact) == sorted(FORMULAS)


def test_every_owasp_prefix_is_neutralised_in_text_columns_only() -> None:
    for prefix in ("=", "+", "-", "@", "\t", "\r"):
        assert csv_cell(prefix + "x", "string") == "'" + prefix + "x"
    assert csv_cell("plain", "string") == "plain"
    assert csv_cell(-1.5, "float64") == "-1.5" and csv_cell(-3, "int64") == "-3"


@pytest.mark.parametrize(
    ("where", "value"), [("seed", 2**90), ("round", 10**30)], ids=["seed", "round"]
)
def test_a_big_integer_skips_and_names_its_file(
    study: Path, tmp_path: Path, where: str, value: int
) -> None:
    pytest.importorskip("pyarrow")
    path = study / "example-two-rounds.json"
    data = json.loads(path.read_text())
    if where == "seed":
        data["rounds"][0]["seed"] = value
    else:
        data["demonstrations"][0]["round"] = value
    path.write_text(json.dumps(data))
    tables = study_tables(study)
    assert [p.name for p, _ in tables.skipped] == ["example-two-rounds.json"]
    # Refused where it is read (a seed past 2**63 - 1 is not a session's), or by its column.
    reason = tables.skipped[0][1]
    assert "64-bit" in reason or "number" in reason or "less than or equal to" in reason
    written = write_tables(tables, tmp_path / "p", "parquet")
    assert len(written) == 4 and tables.sessions == 3
    from engine.session.export_imitation import imitation_export

    arrays = imitation_export(study)  # the .npz: a round of 10**30 is named, not raised
    assert len(arrays.arrays) + len(arrays.skipped) == 4


def test_a_folder_of_unreadable_files_never_replaces_a_good_export(
    study: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    assert main(["export", "--sessions-dir", str(study), "--out", str(out)]) == 0
    good = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    broken = tmp_path / "broken"
    broken.mkdir()
    for name in ("a.json", "b.json"):
        (broken / name).write_text("{")
    capsys.readouterr()
    for extra in ([], ["--force"], ["--format", "imitation", "--force"]):
        assert main(["export", "--sessions-dir", str(broken), "--out", str(out), *extra]) == 1
        err = capsys.readouterr().err
        assert "skipped a.json" in err and "nothing was written" in err
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == good
