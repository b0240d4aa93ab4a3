"""The SB3 baseline benchmark (issue 24): a predictor's greedy actions become the policy table
that the exact evaluation scores, so SB3 and this project are measured the same way."""

from __future__ import annotations

import numpy as np
import pytest

from benchmarks.bench_baselines import CONFIG, greedy_policy, optimum_row, sb3_row
from engine.planning import exact_evaluation, optimal_policy


def test_the_greedy_table_of_the_optimal_predictor_is_the_optimum() -> None:
    optimum = optimal_policy(CONFIG)
    policy = greedy_policy(CONFIG, lambda obs: optimum[obs[:, 0], obs[:, 1]])
    np.testing.assert_array_equal(policy, optimum)
    row = optimum_row()
    assert row.win_rate == pytest.approx(exact_evaluation(CONFIG, optimum).win_rate)
    assert 0.7 < row.win_rate < 0.9  # the figure: 0.79


def test_a_predictor_giving_the_wrong_count_is_refused() -> None:
    with pytest.raises(ValueError, match="expected 256 actions"):
        greedy_policy(CONFIG, lambda obs: np.zeros(3))


def test_sb3_trains_and_is_evaluated_exactly() -> None:
    pytest.importorskip("stable_baselines3")
    row = sb3_row("DQN", 256)  # DQN: PPO collects 2048 steps whatever it is asked
    assert row.trained_on == "256 env steps" and 0.0 <= row.win_rate <= 1.0
