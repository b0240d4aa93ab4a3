"""What the corrective loop rests on: the more careful games a training set holds, the better
the agent it teaches; and the people learner gets more out of a mixed set (issues 5, 11).

MaxEnt IRL matches the visitation of the whole training set, so with equal weights (the
paper's learner) k careful games (the corrective demonstrator after `distance_to_monster:
farther`) and 15 − k naive ones teach an agent that wins roughly in proportion to k (slip 0,
seeds 0–2: 0.46 / 0.75 / 1.00 for k = 0 / 8 / 15). The people learner (time never pays, a
lost game weighs 0.3) reads the same sets better. A learner that ignored the careful games,
or let one naive game outweigh them, fails this test.
"""

from __future__ import annotations

import numpy as np

from engine.irl import IRLSettings, learn_reward
from engine.loop.corrective import HOLE_FEAR_REWARD
from engine.loop.weights import demonstration_weights
from engine.planning import Belief, exact_evaluation
from engine.simulation import simulate_demonstrations
from engine.world.config import WorldConfig

CAREFUL = Belief(monster="avoid", hole_reward=HOLE_FEAR_REWARD)
"""The corrective demonstrator's belief once told to keep away from the monster and holes."""


def _mean_win_rate(config: WorldConfig, careful: int, learner: str) -> float:
    """Mean exact win rate over seeds 0–2 of agents taught `careful` + (15 − careful) games."""
    rates = []
    for seed in (0, 1, 2):
        demos = simulate_demonstrations(config, CAREFUL, careful, 1000 + seed)
        demos += simulate_demonstrations(
            config, "naive", 15 - careful, 2000 + seed, first_index=careful
        )
        weights = demonstration_weights(demos, round_index=0, learner=learner)  # type: ignore[arg-type]
        settings = IRLSettings.paper() if learner == "paper" else IRLSettings()
        learned = learn_reward(
            config, demos, seed=seed, settings=settings, weights=[weights[d.id] for d in demos]
        )
        rates.append(exact_evaluation(config, learned.policy).win_rate)
    return float(np.mean(rates))


def test_more_careful_games_teach_a_better_agent() -> None:
    config = WorldConfig(slip=0.0)
    rates = {k: _mean_win_rate(config, k, "paper") for k in (0, 8, 15)}
    print(f"paper learner, slip 0, careful games of 15 -> mean win rate: {rates}")
    assert rates[0] + 0.1 < rates[8] < rates[15] - 0.1, rates
    assert rates[15] >= 0.95, rates


def test_the_people_learner_reads_a_mixed_set_better() -> None:
    for slip in (0.0, 0.1):
        config = WorldConfig(slip=slip)
        people = {k: _mean_win_rate(config, k, "people") for k in (0, 5)}
        paper = {k: _mean_win_rate(config, k, "paper") for k in (0, 5)}
        print(f"slip {slip}: people {people}, paper {paper}")
        assert people[5] >= people[0], people
        assert all(people[k] >= paper[k] for k in people), (people, paper)
