"""A world's tabular model and its demonstrations as plain arrays, for the `imitation` library.

Researchers compare this project's learner with imitation's MCE IRL and BC, but imitation
cannot be installed beside the project (it pins an older Gymnasium), and its MCE IRL reads
observations as state ids: given `[agent, monster]` pairs it learns nothing and says nothing.
So the export is a `.npz` of numbers only (`numpy.load(path)` needs no pickle and no code of
ours) that imitation's own virtual environment loads in a few lines (README, "imitation"):

- `transition` `(S, A, S)` float64: `P[s, a, s']` (`TabularModel.P`; the last state, S − 1, is
  absorbing; a hole, goal or eaten state moves to it).
- `initial_state_dist` `(S,)`: the distribution of s_0.
- `reward` `(S,)`: the true reward for entering s (`TabularModel.entry_reward`; 0 absorbing).
  Summed over s_1 ... s_T it is a game's return; imitation also pays R(s_0), the same −1 for
  every game, which changes no policy.
- `horizon` `()` int: T, the longest game's steps (at most `max_steps`), as the project's
  learner plans (DESIGN §5).
- `obs` `(N, T + 1)` int64: each game's state ids s_0 ... s_T, padded after its end with the
  absorbing state, so the visit counts are the project's empirical visitation exactly.
- `acts` `(N, T)` int64: the key pressed at each step (padding: 0); `rews` `(N, T)` float64:
  the step's reward (padding: 0); `lengths` `(N,)`: each game's real number of steps.
- `terminal` `(N,)` bool (False: a timeout), `round` `(N,)`, `demonstration_ids` `(N,)` text.
- `state_agent`, `state_monster` `(S,)`: the cells of each state (−1: absorbing);
  `goal_state` `(S,)` bool, so a policy's win rate is its occupancy of the goal states;
  `features` `(S, 5)`: the project's five features (absorbing: zeros), in `feature_names`.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import IO

import numpy as np

from engine.demonstration_checks import validate_demonstrations
from engine.demonstrations import Demonstration
from engine.features import FEATURE_NAMES, feature_matrix
from engine.model import TabularModel
from engine.world.config import WorldConfig

IMITATION_FORMAT_VERSION = 1
"""Version of the `.npz` layout (the `format_version` array)."""


def padded_horizon(demonstrations: Sequence[Demonstration], max_steps: int) -> int:
    """T: the longest game's steps, at most `max_steps` (the project learner's horizon)."""
    return min(max(demo.length for demo in demonstrations), max_steps)


def imitation_arrays(
    config: WorldConfig, demonstrations: Sequence[Demonstration]
) -> dict[str, np.ndarray]:
    """The arrays of the module docstring for `demonstrations` played in `config`'s world.

    Raises `DemonstrationError` (naming the game) for a game the world could not produce:
    its states would have no id.
    """
    demos = list(demonstrations)
    validate_demonstrations(config, demos)
    model = TabularModel.from_config(config)
    horizon = padded_horizon(demos, config.max_steps)
    n = len(demos)
    obs = np.full((n, horizon + 1), model.absorbing, dtype=np.int64)
    acts = np.zeros((n, horizon), dtype=np.int64)
    rews = np.zeros((n, horizon), dtype=np.float64)
    for i, demo in enumerate(demos):
        states = [model.state_index(agent, monster) for agent, monster in demo.states()]
        obs[i, : len(states)] = states
        acts[i, : demo.length] = [step.intended_action for step in demo.steps]
        rews[i, : demo.length] = [step.reward for step in demo.steps]
    features = np.zeros((model.n_states, len(FEATURE_NAMES)))
    features[:-1] = feature_matrix(model)
    goal = np.array([outcome == "goal" for outcome in model.outcome_of_state], dtype=bool)
    return {
        "format_version": np.array(IMITATION_FORMAT_VERSION),
        "transition": np.asarray(model.P, dtype=np.float64),
        "initial_state_dist": np.asarray(model.start_distribution, dtype=np.float64),
        "reward": np.asarray(model.entry_reward, dtype=np.float64),
        "horizon": np.array(horizon),
        "obs": obs,
        "acts": acts,
        "rews": rews,
        "lengths": np.array([demo.length for demo in demos], dtype=np.int64),
        "terminal": np.array([demo.outcome != "timeout" for demo in demos], dtype=bool),
        "round": np.array([demo.round for demo in demos], dtype=np.int64),
        "demonstration_ids": np.array([demo.id for demo in demos], dtype=str),
        "state_agent": np.asarray(model.state_agent, dtype=np.int64),
        "state_monster": np.asarray(model.state_monster, dtype=np.int64),
        "goal_state": goal,
        "features": features,
        "feature_names": np.array(FEATURE_NAMES, dtype=str),
        "map_name": np.array(config.map_name),
        "slip": np.array(config.slip),
    }


def save_arrays(target: Path | str | IO[bytes], arrays: dict[str, np.ndarray]) -> None:
    """Write `arrays` as a compressed `.npz` (P is mostly zeros: it packs to a few percent)."""
    np.savez_compressed(target, **arrays)  # type: ignore[arg-type]
