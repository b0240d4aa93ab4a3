"""`IRLSettings`: every hyperparameter of reward learning, with documented defaults.

One frozen dataclass so that a session can store exactly the settings a reward was learned
with (DESIGN §5) and a researcher can change one of them without touching the trainer.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace
from typing import Any

from engine.irl.reward_shape import RewardShape

MAX_HIDDEN_SIZE = 1024
"""Widest reward network: 5 → 1024 → 1024 → 1 holds about a million weights (4 MB). A file
asking for 100,000 tried to allocate 40 GB."""

MAX_ITERATIONS = 10_000
"""Most Adam steps (and the most `min_iterations` and `patience`): 100 times the default. A
file asking for 10**9 trained for ever."""

MAX_DENSE_STATES = 2_500
"""Largest world given a dense transition matrix (16x16's 2,305 states take 170 MB dense;
the matrix grows with the square of the states)."""

_LIMITS = {
    "hidden_size": (1, MAX_HIDDEN_SIZE),
    "max_iterations": (1, MAX_ITERATIONS),
    "patience": (1, MAX_ITERATIONS),
    "min_iterations": (0, MAX_ITERATIONS),
    "dense_state_limit": (0, MAX_DENSE_STATES),
}
"""The whole-number settings and their bounds: the learner's, a session file's and any
caller's (a session's stored settings are checked by these on load)."""


@dataclass(frozen=True)
class IRLSettings:
    """Hyperparameters of Deep MaxEnt IRL, with the defaults measured in issue 3.

    Args:
        hidden_size: width h of the reward network 5 → h → h → 1 (ReLU between).
        learning_rate: Adam's step size.
        weight_decay: AdamW's decoupled weight decay. With the bound below it keeps the
            reward scale from growing without limit (states never demonstrated are
            otherwise pushed towards −∞).
        reward_bound: R_max; the reward is `R_max · tanh(net(x))`, so it stays in
            (−R_max, R_max). 0 or `inf` means unbounded (the dual is then unbounded too:
            15 noisy demonstrations cannot be matched exactly, DESIGN §5). 60 leaves room
            for a goal worth many steps of walking, so the agent is patient enough to wait
            for the monster to pass (at 30 it took risky short cuts).
        reward_spread: λ of a smoothness prior on the reward of ordinary states: the loss
            adds `λ · Σ_s (r(s) − mean r)²` over the non-terminal states. Fifteen games
            visit a few states many times by chance (where the monster happened to be);
            without the prior the network explains that chance as liking those states,
            and the plan learned from it loops or takes risks. With it, what sets the
            states apart is what ends a game (goal, hole, monster) and the cost of time,
            which is what the demonstrations show. 0 turns it off.
        max_iterations: hard cap on Adam steps. The `people` learner runs a fixed budget of
            100 (`min_iterations` equal): the plateau rule below never fired before the cap
            in any run measured on 4x4, 8x8 and 16x16 (issue 11), so "converged" meant
            nothing; 100 steps learn as well as 150 (mixtures of careful and naive games,
            seeds 0-4, exact) at two thirds of the time. The paper learner keeps 150.
        min_iterations: never stop before this many steps (the loss barely moves at first).
        tolerance: the stopping rule's threshold on the loss improvement (per unit of
            horizon, i.e. the loss divided by T + 1).
        patience: stop when the best loss has improved by less than `tolerance` over the
            last `patience` iterations.
        dense_state_limit: worlds with at most this many states use a dense transition
            matrix (faster for small S); larger ones use the sparse CSR.
        progress_interval: the least number of seconds between progress callbacks (the last
            iteration is always reported).
        time_never_pays: the `people` learner's reward (DESIGN §5): every ordinary state's
            reward is `−ordinary_bound · sigmoid(net(x) − ordinary_offset)` < 0, terminal
            states keep `reward_bound · tanh(net(x))`. Off: the paper's free-sign reward.
        ordinary_bound: R_o, the most one ordinary step can cost.
        ordinary_offset: c; an untrained network's step costs `R_o · sigmoid(−c)`.
    """

    hidden_size: int = 64
    learning_rate: float = 3e-3
    weight_decay: float = 1e-3
    reward_bound: float = 60.0
    reward_spread: float = 0.1
    max_iterations: int = 100
    min_iterations: int = 100
    tolerance: float = 1e-4
    patience: int = 30
    dense_state_limit: int = 100
    progress_interval: float = 0.1
    time_never_pays: bool = True
    ordinary_bound: float = 10.0
    ordinary_offset: float = 2.0

    @classmethod
    def paper(cls, **changes: Any) -> IRLSettings:
        """The paper's learner as the first version shipped it: free-sign reward, and the
        plateau stopping rule (the `paper` learner reproduces its figures bit for bit)."""
        return replace(cls(time_never_pays=False, max_iterations=150), **changes)

    def __post_init__(self) -> None:
        for name, (least, most) in _LIMITS.items():
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or not least <= value <= most:
                raise ValueError(
                    f"{name} must be a whole number from {least} to {most:,}, got {value!r}"
                )
        if not (math.isfinite(self.learning_rate) and self.learning_rate > 0):
            raise ValueError(f"learning_rate must be > 0, got {self.learning_rate!r}")
        names = ("weight_decay", "reward_spread", "tolerance", "progress_interval")
        for name in (*names, "ordinary_bound"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
        if not math.isfinite(self.ordinary_offset):
            raise ValueError(f"ordinary_offset must be finite, got {self.ordinary_offset!r}")
        if math.isnan(self.reward_bound) or self.reward_bound < 0:
            raise ValueError(
                f"reward_bound must be >= 0 (0 or inf: unbounded), got {self.reward_bound!r}"
            )

    @property
    def bounded(self) -> bool:
        """Whether the reward goes through the `tanh` bound."""
        return 0 < self.reward_bound < math.inf

    @property
    def shape(self) -> RewardShape:
        """How the network's raw output becomes the reward (`engine.irl.reward_shape`)."""
        return RewardShape(
            bound=self.reward_bound,
            time_never_pays=self.time_never_pays,
            ordinary_bound=self.ordinary_bound,
            offset=self.ordinary_offset,
        )

    def to_dict(self) -> dict[str, Any]:
        """The settings as plain JSON-ready values (a session stores them)."""
        return asdict(self)
