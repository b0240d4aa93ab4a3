"""What the corrective loop rests on: the more careful games a training set holds, the better
the agent it teaches (issue 5's measured cause of the missed loop target).

MaxEnt IRL matches the visitation of the whole training set, so from k careful games (the
corrective demonstrator after `distance_to_monster: farther`) and 15 − k naive ones the agent
wins roughly in proportion to k. Measured, slip 0, seeds 0–2: 0.46 / 0.75 / 1.00 for
k = 0 / 8 / 15. A learner that ignored the careful games, or let one naive game outweigh
them, fails this test.
"""

from __future__ import annotations

import numpy as np

from engine.irl import learn_reward
from engine.loop.corrective import HOLE_FEAR_REWARD
from engine.planning import Belief, exact_evaluation
from engine.simulation import simulate_demonstrations
from engine.world.config import WorldConfig

CAREFUL = Belief(monster="avoid", hole_reward=HOLE_FEAR_REWARD)
"""The corrective demonstrator's belief once told to keep away from the monster and holes."""


def _mean_win_rate(config: WorldConfig, careful: int) -> float:
    """Mean exact win rate over seeds 0–2 of agents taught `careful` + (15 − careful) games."""
    rates = []
    for seed in (0, 1, 2):
        demos = simulate_demonstrations(config, CAREFUL, careful, 1000 + seed)
        demos += simulate_demonstrations(
            config, "naive", 15 - careful, 2000 + seed, first_index=careful
        )
        learned = learn_reward(config, demos, seed=seed)
        rates.append(exact_evaluation(config, learned.policy).win_rate)
    return float(np.mean(rates))


def test_more_careful_games_teach_a_better_agent() -> None:
    config = WorldConfig(slip=0.0)
    rates = {k: _mean_win_rate(config, k) for k in (0, 8, 15)}
    print(f"slip 0, careful games of 15 -> mean win rate: {rates}")
    assert rates[0] + 0.1 < rates[8] < rates[15] - 0.1, rates
    assert rates[15] >= 0.95, rates
