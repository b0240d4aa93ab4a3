"""The headless experiment: rows, session files, plots (its targets: test_loop_targets.py)."""

from __future__ import annotations

from pathlib import Path

from engine.loop.experiment import ROW_KEYS, ExperimentSettings, run_experiment
from engine.loop.report import format_table, write_violin_plots
from engine.session import SessionStore


def test_rows_and_session_files(tmp_path: Path) -> None:
    settings = ExperimentSettings(
        slips=(0.1,), rounds=1, episodes=50, sessions_dir=tmp_path, workers=1
    )
    result = run_experiment(settings)
    assert [tuple(row) for row in result.rows] == [ROW_KEYS] * 2
    assert [row["round"] for row in result.rows] == [0, 1]
    assert all(row["episodes"] == 50 and row["slip"] == 0.1 for row in result.rows)
    entries = SessionStore(tmp_path).list()
    assert len(entries) == 1 and entries[0].ok
    saved = SessionStore(tmp_path).load(entries[0].path)
    assert len(saved.demonstrations) == 20 and len(saved.rounds) == 2
    assert saved.rounds[1].sampled_ids and saved.rounds[-1].choice == "finish"
    assert {d.source for d in saved.demonstrations} == {"naive", "corrective"}


def test_parallel_runs_give_the_serial_figures() -> None:
    base = ExperimentSettings(slips=(0.0, 0.2), rounds=0, episodes=50, workers=1)
    serial = run_experiment(base)
    parallel = run_experiment(ExperimentSettings(slips=(0.0, 0.2), rounds=0, episodes=50))
    strip = [{k: v for k, v in row.items() if k != "train_seconds"} for row in serial.rows]
    assert strip == [{k: v for k, v in r.items() if k != "train_seconds"} for r in parallel.rows]


def test_table_and_plots(tmp_path: Path) -> None:
    result = run_experiment(
        ExperimentSettings(slips=(0.0,), seeds=(0, 1), rounds=1, episodes=50, workers=1)
    )
    table = format_table(result.rows)
    assert "slip 0" in table and " [" in table and table.count("\n") == 4
    paths = write_violin_plots(result.sessions, tmp_path)
    assert [p.name for p in paths] == ["shap_violins_slip_0.png"]
    assert paths[0].read_bytes()[:4] == b"\x89PNG"
