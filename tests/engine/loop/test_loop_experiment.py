"""The headless experiment: rows, session files, plots (its targets: test_loop_targets.py)."""

from __future__ import annotations

from pathlib import Path

from engine.loop.experiment import ROW_KEYS, ExperimentSettings, run_experiment
from engine.loop.report import format_table, write_violin_plots
from engine.session import SessionStore


def test_rows_and_session_files(tmp_path: Path) -> None:
    # Slip 0.2, seed 0: round 0 is below its best, so the simulated person plays on (at slip
    # 0.1 that round is at its best and they would finish: test_loop_targets.py).
    settings = ExperimentSettings(
        slips=(0.2,), rounds=1, episodes=50, sessions_dir=tmp_path, workers=1
    )
    result = run_experiment(settings)
    assert [tuple(row) for row in result.rows] == [ROW_KEYS] * 2
    assert [row["round"] for row in result.rows] == [0, 1]
    assert all(row["episodes"] == 50 and row["slip"] == 0.2 for row in result.rows)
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


def test_a_first_round_without_a_won_game_plays_on_until_one_wins() -> None:
    """DESIGN §9: a round never trains on failures alone. With 3 naive games at slip 0.2 some
    seeds win none; the simulated demonstrator plays on, as a person would be asked to."""
    settings = ExperimentSettings(
        slips=(0.2,),
        seeds=tuple(range(12)),
        rounds=0,
        initial_demonstrations=3,
        exact_evaluation=True,
        workers=1,
    )
    result = run_experiment(settings)
    assert len(result.rows) == 12
    lengths = [len(s.demonstrations) for s in result.sessions]
    assert max(lengths) > 3  # some seed needed more games
    for session in result.sessions:
        outcomes = [d.outcome for d in session.demonstrations]
        assert "goal" in outcomes
        assert "goal" not in outcomes[3:-1]  # it stopped at the first won extra game
