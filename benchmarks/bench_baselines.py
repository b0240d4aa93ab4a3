"""The baseline a reinforcement-learning user picks first: Stable-Baselines3's PPO and DQN.

Both with their default settings, trained for 50,000 environment steps on the 4x4 map at slip
0.1 (`gymnasium.make("WumpusWorld-v0", slip=0.1)`, the registered 100-step limit), beside this
project's learner from 15 optimal games and the optimum. Every policy is evaluated the same
way: its greedy action in each (agent, monster) cell pair, then the exact win rate and mean
return on the tabular model (`exact_evaluation`, no sampling noise). Run:
`python -m benchmarks.run baselines` (needs `pip install 'wumpus-tui[baselines]'`; a few
minutes on two cores). What to expect: defaults that never see the goal's reward learn to end
the episode early (a hole or the monster), winning close to never; the learner from 15 games
wins about as often as the optimum does.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from benchmarks.timing import print_table
from engine.planning import exact_evaluation, optimal_policy
from engine.world.config import WorldConfig

CONFIG = WorldConfig(slip=0.1)
STEPS = 50_000
GAMES = 15


@dataclass(frozen=True)
class BaselineRow:
    """One method's result: its name, what it trained on, seconds, and the exact outcome."""

    method: str
    trained_on: str
    seconds: float
    win_rate: float
    mean_return: float


def greedy_policy(config: WorldConfig, act: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
    """The table `policy[agent, monster]` of a predictor's action for every observation.

    `act` takes the `(ncells * ncells, 2)` batch of observations `[agent, monster]` and gives
    one action each; pairs the world never reaches are asked too (exact evaluation never
    visits them).
    """
    ncells = config.world_map.ncells
    agents, monsters = np.meshgrid(np.arange(ncells), np.arange(ncells), indexing="ij")
    observations = np.stack([agents.ravel(), monsters.ravel()], axis=1).astype(np.int64)
    actions = np.asarray(act(observations), dtype=np.int64).reshape(-1)
    if actions.shape != (ncells * ncells,):
        raise ValueError(f"expected {ncells * ncells} actions, got shape {actions.shape}")
    return actions.reshape(ncells, ncells)


def evaluated(
    method: str, trained_on: str, seconds: float, policy: np.ndarray, config: WorldConfig
) -> BaselineRow:
    """The row of a policy, evaluated exactly on the tabular model."""
    result = exact_evaluation(config, policy)
    return BaselineRow(method, trained_on, seconds, result.win_rate, result.mean_return)


def sb3_row(algorithm: str, steps: int, *, seed: int = 0, config: WorldConfig = CONFIG):
    """Train SB3's `algorithm` ("PPO" or "DQN", default settings) for `steps` steps."""
    import gymnasium
    import stable_baselines3
    import torch

    import engine  # noqa: F401 - registers WumpusWorld-v0

    torch.set_num_threads(1)
    env = gymnasium.make(
        "WumpusWorld-v0",
        map_name=config.map_name,
        slip=config.slip,
        monster_start=config.monster_start,
        max_steps=config.max_steps,
    )
    start = time.perf_counter()
    model = getattr(stable_baselines3, algorithm)("MlpPolicy", env, seed=seed, device="cpu")
    # A logger that writes nowhere: SB3's default leaves a folder in the temp dir per run.
    from stable_baselines3.common.logger import Logger

    model.set_logger(Logger(folder=None, output_formats=[]))
    model.learn(total_timesteps=steps)
    seconds = time.perf_counter() - start
    policy = greedy_policy(config, lambda obs: model.predict(obs, deterministic=True)[0])
    env.close()
    return evaluated(f"SB3 {algorithm} (defaults)", f"{steps} env steps", seconds, policy, config)


def learner_row(games: int = GAMES, *, seed: int = 0, config: WorldConfig = CONFIG):
    """This project's learner (`learn_reward`, default settings) from `games` optimal games."""
    from engine.irl import learn_reward
    from engine.simulation import simulate_demonstrations

    demos = simulate_demonstrations(config, "optimal", games, seed=seed)
    start = time.perf_counter()
    learned = learn_reward(config, demos, seed=seed)
    seconds = time.perf_counter() - start
    steps = sum(demo.length for demo in demos)
    trained_on = f"{games} games ({steps} steps)"
    return evaluated("wumpus learn_reward", trained_on, seconds, learned.policy, config)


def optimum_row(config: WorldConfig = CONFIG) -> BaselineRow:
    """The optimal policy (dynamic programming on the exact model)."""
    start = time.perf_counter()
    policy = optimal_policy(config)
    return evaluated("optimum", "the exact model", time.perf_counter() - start, policy, config)


def main(steps: int = STEPS) -> list[BaselineRow]:
    """Print the table; without stable-baselines3 say how to install it and print the rest."""
    rows = [learner_row(), optimum_row()]
    try:
        import stable_baselines3  # noqa: F401
    except ImportError:
        print("stable-baselines3 is not installed: pip install 'wumpus-tui[baselines]'")
    else:
        rows = [sb3_row("PPO", steps), sb3_row("DQN", steps), *rows]
    print_table(
        f"Baselines on {CONFIG.map_name}, slip {CONFIG.slip}: exact win rate of the greedy policy",
        ("method", "trained on", "seconds", "win rate", "mean return"),
        [(r.method, r.trained_on, r.seconds, f"{r.win_rate:.4f}", r.mean_return) for r in rows],
    )
    return rows


if __name__ == "__main__":
    main()
