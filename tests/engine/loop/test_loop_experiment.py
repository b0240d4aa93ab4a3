"""The headless experiment: rows, session files, plots, and the loop targets of DESIGN §13."""

from __future__ import annotations

import statistics
from pathlib import Path

import pytest

from engine.loop.experiment import ROW_KEYS, ExperimentSettings, run_experiment
from engine.loop.report import format_table, write_violin_plots
from engine.session import SessionStore

OPTIMUM = {0.0: 1.00, 0.1: 0.79, 0.2: 0.60}
"""Exact win rates of the optimal demonstrator (DESIGN §13)."""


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


@pytest.fixture(scope="module")
def loop_figures() -> dict[tuple[str, float, int], float]:
    """Exact win rates per (condition, slip, round), mean over seeds 0-2 (54 rounds)."""
    figures: dict[tuple[str, float, int], list[float]] = {}
    for condition in ("explained", "none"):
        settings = ExperimentSettings(
            seeds=(0, 1, 2), rounds=2, condition=condition, exact_evaluation=True
        )
        for row in run_experiment(settings).rows:
            key = (condition, row["slip"], row["round"])
            figures.setdefault(key, []).append(row["win_rate"])
    return {key: statistics.fmean(values) for key, values in figures.items()}


def _shown(figures: dict[tuple[str, float, int], float]) -> str:
    """Every figure, for the failure message (the report quotes them)."""
    return "win rates (mean of seeds 0-2), condition slip round: " + "; ".join(
        f"{c} {s:g} {r}: {v:.3f}" for (c, s, r), v in sorted(figures.items())
    )


@pytest.mark.xfail(
    reason="DESIGN §13 slip-0 target not reached: by round 2 the uniform draw keeps about "
    "half naive demonstrations in the training set and MaxEnt IRL matches that mixture "
    "(measured 0.61 / 0.48 / 0.44 at slip 0 / 0.1 / 0.2; issue 5 note)",
    strict=True,  # a change that meets the target must be noticed
)
def test_loop_win_rate_targets(loop_figures: dict[tuple[str, float, int], float]) -> None:
    """By round 2 `explained` wins >= 0.80 x optimum at slip 0 and >= 0.55 x at 0.1 and 0.2."""
    shown = _shown(loop_figures)
    assert loop_figures[("explained", 0.0, 2)] >= 0.80 * OPTIMUM[0.0], shown
    assert loop_figures[("explained", 0.1, 2)] >= 0.55 * OPTIMUM[0.1], shown
    assert loop_figures[("explained", 0.2, 2)] >= 0.55 * OPTIMUM[0.2], shown


@pytest.mark.xfail(
    reason="DESIGN §13: explained beats none by 0.05 (uniform draw) and 0.09 (recency draw) "
    "on average at round 2, not 0.10 (issue 5 note)",
    strict=True,  # a change that meets the target must be noticed
)
def test_explained_beats_none(loop_figures: dict[tuple[str, float, int], float]) -> None:
    """By round 2 `explained` beats `none` by >= 0.10 in win rate, mean over slip levels."""
    explained = statistics.fmean(loop_figures[("explained", s, 2)] for s in OPTIMUM)
    none = statistics.fmean(loop_figures[("none", s, 2)] for s in OPTIMUM)
    assert explained - none >= 0.10, _shown(loop_figures)
