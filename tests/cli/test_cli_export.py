"""`wumpus-tui export` (issue 14): a sessions folder → tables pandas reads in one line; bad
files are named and skipped, never fatal."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import pandas as pd
import pytest

from engine.features import FEATURE_NAMES
from engine.session import Interview, SessionStore
from engine.session.export import ROUND_COLUMNS, study_tables
from wumpus_tui.cli import main

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "sessions"


@pytest.fixture
def study(tmp_path: Path) -> Path:
    """The example sessions, one of them with interview answers, a broken file and a stray."""
    folder = tmp_path / "study"
    folder.mkdir()
    for path in EXAMPLES.glob("*.json"):
        shutil.copy(path, folder / path.name)
    store = SessionStore(folder)
    session = store.load(folder / "example-two-rounds.json")
    session = session.changed(
        interview=Interview(
            answers={"understood": "mostly", "improve": "bigger letters, please"},
            completed_at="2026-12-15T03:00:00+00:00",
        )
    )
    store.save(session)
    (folder / "broken.json").write_text("{", encoding="utf-8")
    (folder / "not-a-session.json").write_text('{"hello": 1}', encoding="utf-8")
    (folder / ".example-slip-0.json.tmp").write_text("{", encoding="utf-8")  # never listed
    return folder


def test_export_writes_three_csv_tables_that_pandas_reads(
    study: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    assert main(["export", "--sessions-dir", str(study), "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert "Exported 4 sessions" in captured.out and "2 unreadable skipped" in captured.out
    assert "skipped broken.json:" in captured.err
    assert "skipped not-a-session.json:" in captured.err
    assert ".tmp" not in captured.err

    session = SessionStore(study).load(study / "example-two-rounds.json")
    rounds = pd.read_csv(out / "rounds" / "rounds.csv")
    assert tuple(rounds.columns) == ROUND_COLUMNS
    assert len(rounds) == sum(
        len(SessionStore(EXAMPLES).load(path).rounds) for path in EXAMPLES.glob("*.json")
    )
    mine = rounds[rounds.session_id == "example-two-rounds"].set_index("round")
    for record in session.rounds:
        row = mine.loc[record.index]
        assert row.win_rate == pytest.approx(record.evaluation.win_rate)
        assert row.mean_return == pytest.approx(record.evaluation.mean_return)
        assert row.timeout_rate == pytest.approx(record.evaluation.timeout_rate)
        assert row.condition == session.condition
        assert row.learner == getattr(session.loop, "learner", "paper")
        assert row.explanation_model == record.explanation.model
        assert row.fallbacks == int(record.explanation.fallback_from is not None)
        for summary in record.shap:
            assert row[f"shap_{summary.name}_mean_abs"] == pytest.approx(summary.mean_abs)
            assert row[f"shap_{summary.name}_effect"] == summary.effect
    assert {f"shap_{name}_direction" for name in FEATURE_NAMES} <= set(rounds.columns)

    games = pd.read_csv(out / "demonstrations" / "demonstrations.csv")
    assert len(games) == sum(
        len(SessionStore(EXAMPLES).load(path).demonstrations) for path in EXAMPLES.glob("*.json")
    )
    assert games.excluded.dtype == bool and not games.excluded.any()
    mine = games[games.session_id == "example-two-rounds"].set_index("demonstration_id")
    first = session.demonstrations[0]
    assert mine.loc[first.id, "length"] == first.length
    assert mine.loc[first.id, "outcome"] == first.outcome
    assert mine.loc[first.id, "return"] == pytest.approx(first.return_)
    assert mine.loc[first.id, "source"] == first.source
    assert str(mine.loc[session.rounds[1].training_set[0], "trained_in_rounds"]).endswith("1")

    answers = pd.read_csv(out / "interview" / "interview.csv")
    assert list(answers.question) == ["understood", "improve"]
    assert list(answers.answer) == ["mostly", "bigger letters, please"]
    assert set(answers.session_id) == {"example-two-rounds"}


def test_parquet_matches_the_csv(study: Path, tmp_path: Path) -> None:
    pytest.importorskip("pyarrow")
    assert main(["export", "--sessions-dir", str(study), "--out", str(tmp_path / "c")]) == 0
    assert (
        main(
            [
                "export",
                "--sessions-dir",
                str(study),
                "--out",
                str(tmp_path / "p"),
                "--format",
                "parquet",
            ]
        )
        == 0
    )
    for name in ("rounds", "demonstrations", "interview"):
        from_csv = pd.read_csv(tmp_path / "c" / name / f"{name}.csv")
        from_parquet = pd.read_parquet(tmp_path / "p" / name / f"{name}.parquet")
        assert list(from_parquet.columns) == list(from_csv.columns)
        assert len(from_parquet) == len(from_csv)
    rounds = pd.read_parquet(tmp_path / "p" / "rounds" / "rounds.parquet")
    assert rounds.win_rate.dtype.kind == "f"


def test_parquet_without_pyarrow_is_a_clear_error(
    study: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys
) -> None:
    monkeypatch.setitem(sys.modules, "pyarrow", None)
    argv = ["export", "--sessions-dir", str(study), "--out", str(tmp_path), "--format", "parquet"]
    assert main(argv) == 1
    assert "pip install 'wumpus-tui[parquet]'" in capsys.readouterr().err


def test_a_missing_folder_is_a_clear_error(tmp_path: Path, capsys) -> None:
    assert main(["export", "--sessions-dir", str(tmp_path / "nope"), "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert "does not exist" in err and "Traceback" not in err


def test_an_empty_folder_exports_empty_tables_with_their_columns(tmp_path: Path) -> None:
    (tmp_path / "empty").mkdir()
    assert main(["export", "--sessions-dir", str(tmp_path / "empty"), "--out", str(tmp_path)]) == 0
    assert tuple(pd.read_csv(tmp_path / "rounds" / "rounds.csv").columns) == ROUND_COLUMNS
    assert study_tables(tmp_path / "empty").sessions == 0


def test_the_sessions_dir_may_come_before_the_command(study: Path, tmp_path: Path) -> None:
    assert main(["--sessions-dir", str(study), "export", "--out", str(tmp_path / "o")]) == 0
    assert (tmp_path / "o" / "demonstrations" / "demonstrations.csv").is_file()
