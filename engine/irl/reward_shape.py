"""How the network's raw output becomes a reward (DESIGN §5): the bound, and "time never pays".

The paper's learner bounds the reward with `R · tanh(raw)` and leaves its sign free. Played
by people, that lets waiting states earn a positive reward, and the first-step plan then
stands still until the game times out. The `people` learner keeps every ordinary state's
reward at or below 0 by construction (`−R_o · sigmoid(raw − c)`), so every step costs, while
terminal states (goal, hole, monster) stay free in `(−R, R)`. Whether a state is terminal is
read from the five features themselves (a distance of 0 to the goal, a hole or the monster),
so the reward stays a function of the features alone and SHAP explains exactly the reward
the agent plans with.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

TERMINAL_FEATURES = (0, 1, 3)
"""Columns of `FEATURE_NAMES` whose value 0 means the game is over: distance to the goal,
to the nearest hole, and to the monster."""


def terminal_rows(features: Any) -> Any:
    """Boolean mask of the feature rows `(n, 5)` that are terminal states (numpy or torch)."""
    goal, hole, monster = (features[:, i] == 0 for i in TERMINAL_FEATURES)
    return goal | hole | monster


@dataclass(frozen=True)
class RewardShape:
    """The map from raw network output to reward.

    Attributes:
        bound: R; a terminal state's reward (and, without `time_never_pays`, every state's)
            is `R · tanh(raw)`. 0 or inf: unbounded (`raw` itself).
        time_never_pays: ordinary states get `−ordinary_bound · sigmoid(raw − offset)`,
            always < 0 (the `people` learner).
        ordinary_bound: R_o, the largest cost of one ordinary step.
        offset: c; at `raw = 0` a step costs `R_o · sigmoid(−c)`.
    """

    bound: float
    time_never_pays: bool = False
    ordinary_bound: float = 0.0
    offset: float = 0.0

    def __call__(self, raw: Any, terminal: Any) -> Any:
        """The reward of raw outputs `(n,)`; `terminal` is the `terminal_rows` mask."""
        is_numpy = isinstance(raw, np.ndarray)
        if 0 < self.bound < math.inf:
            free = self.bound * (np.tanh(raw) if is_numpy else raw.tanh())
        else:
            free = raw
        if not self.time_never_pays:
            return free
        if is_numpy:
            cost = -self.ordinary_bound / (1.0 + np.exp(-(raw - self.offset)))
            return np.where(terminal, free, cost)
        import torch

        cost = -self.ordinary_bound * torch.sigmoid(raw - self.offset)
        return torch.where(terminal, free, cost)
