"""`study power`: the share of simulated studies that find the difference, with its Wilson
interval; seeded (the same table on the pool and on Ray, issue 23); the CLI prints it."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest
from study_helpers import small_settings

from engine.study import Study
from engine.study.power import power_rows, study_power, wilson_interval


def test_wilson_interval_against_known_values() -> None:
    """Values from the textbook formula (Wilson 1927), 95%."""
    low, high = wilson_interval(0, 10)
    assert low == 0.0 and math.isclose(high, 0.27753, abs_tol=1e-4)
    low, high = wilson_interval(5, 10)
    assert math.isclose(low, 0.23659, abs_tol=1e-4) and math.isclose(high, 0.76341, abs_tol=1e-4)
    low, high = wilson_interval(10, 10)
    assert math.isclose(low, 0.72247, abs_tol=1e-4) and math.isclose(high, 1.0)
    with pytest.raises(ValueError):
        wilson_interval(0, 0)


def _synthetic(gap: float, studies: int = 20, size: int = 8) -> tuple[dict, dict]:
    """Win rates where `explained` beats `none` by `gap`, with a little spread per person."""
    rates, conditions = {}, {}
    for study in range(studies):
        for number in range(1, size + 1):
            condition = "explained" if number % 2 else "none"
            spread = 0.01 * ((number * 7 + study) % 5)
            base = 0.5 + spread + (gap if condition == "explained" else 0.0)
            rates[(study, number)] = (0.4, base)
            conditions[(study, number)] = condition
    return rates, conditions


def test_power_counts_the_studies_whose_interval_lies_above_zero() -> None:
    rates, conditions = _synthetic(0.3)
    (row,) = power_rows(rates, conditions, [("explained", "none")], [8], 20, [1])
    assert (row.found, row.studies, row.power) == (20, 20, 1.0)
    assert math.isclose(row.mean_difference, 0.3, abs_tol=0.03)
    rates, conditions = _synthetic(-0.3)
    (row,) = power_rows(rates, conditions, [("explained", "none")], [8], 20, [1])
    assert (row.found, row.power) == (0, 0.0)
    assert row.high < 0.2  # Wilson: 0 of 20 is still not certainly 0


def test_an_arm_of_one_person_is_not_counted() -> None:
    rates, conditions = _synthetic(0.3, size=2)
    (row,) = power_rows(rates, conditions, [("explained", "none")], [2], 20, [1])
    assert row.studies == 0 and row.power == 0.0


def test_the_pool_and_ray_give_the_same_table(local_ray: Any) -> None:
    settings = small_settings(conditions=("explained", "none"))
    pool = study_power(settings, [4], 2, seed=3, workers=2)
    on_ray = study_power(settings, [4], 2, seed=3, workers=2, cluster="ray")
    assert pool.rows == on_ray.rows
    assert [(r.round, r.studies) for r in pool.rows] == [(1, 2)]


def test_sizes_too_small_for_the_conditions_are_refused() -> None:
    with pytest.raises(ValueError, match="2 per condition"):
        study_power(small_settings(), [4], 2)  # three conditions need 6


def test_the_cli_prints_json_and_writes_the_plot(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from wumpus_tui.cli import main

    folder = tmp_path / "study"
    Study.create(folder, small_settings(conditions=("explained", "none")))
    plot = tmp_path / "power.png"
    argv = ["study", "power", str(folder), "--participants", "4", "--studies", "2", "--json"]
    assert main([*argv, "--plot", str(plot)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["studies"] == 2 and [r["participants"] for r in out["rows"]] == [4]
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and plot.stat().st_size > 1000
    assert main(["study", "power", str(folder), "--participants", "3"]) == 2
