"""The learning targets of DESIGN §5 and the follow-the-teacher check (issue 3).

Each run is 100 iterations on the 4x4 world, so the nine target runs take a few seconds
together. Measured with the defaults, the people learner (seeds 0, 1, 2): 1.00 / 0.70 /
0.57 at slip 0 / 0.1 / 0.2, against targets 0.95 / 0.59 / 0.45 (optimum 1.00 / 0.79 /
0.60); the paper learner measured 1.00 / 0.75 / 0.61.
"""

from __future__ import annotations

import numpy as np
import pytest

from engine.irl import learn_reward
from engine.model import TabularModel
from engine.planning import exact_evaluation
from engine.simulation import simulate_demonstrations
from engine.world.config import WorldConfig

SEEDS = (0, 1, 2)


def _win_rates(slip: float) -> list[float]:
    config = WorldConfig(slip=slip)
    rates = []
    for seed in SEEDS:
        demos = simulate_demonstrations(config, "optimal", 15, seed)
        learned = learn_reward(config, demos, seed=seed)
        rates.append(exact_evaluation(config, learned.policy).win_rate)
    return rates


@pytest.mark.parametrize(("slip", "target"), [(0.0, 0.95), (0.1, 0.59), (0.2, 0.45)])
def test_win_rate_target(slip: float, target: float) -> None:
    rates = _win_rates(slip)
    print(f"slip {slip}: win rates {np.round(rates, 3)} mean {np.mean(rates):.3f}")
    assert np.mean(rates) >= target


def test_learner_follows_its_teacher() -> None:
    """On the states 15 naive demonstrations visit, the policy mostly repeats their actions."""
    config = WorldConfig()
    model = TabularModel.from_config(config)
    agree = total = 0
    for seed in SEEDS:
        demos = simulate_demonstrations(config, "naive", 15, seed)
        learned = learn_reward(config, demos, seed=seed)
        for demo in demos:
            for step in demo.steps:
                model.state_index(step.agent, step.monster)  # a real joint state
                agree += int(learned.policy[step.agent, step.monster] == step.intended_action)
                total += 1
    print(f"agreement with the naive demonstrator: {agree / total:.3f}")
    assert agree / total >= 0.70
