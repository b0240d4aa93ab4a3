"""The reward network 5 → h → h → 1 (DESIGN §5): its torch form and a numpy copy.

Training uses torch (imported inside the functions, so `import engine.irl` stays light);
what it hands back is a numpy copy of the weights in float64, which evaluates the same
function without torch, from any thread, and pickles — what SHAP and sessions need.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from engine.irl.reward_shape import TERMINAL_FEATURES, RewardShape, terminal_rows

if TYPE_CHECKING:
    import torch

N_FEATURES = 5
"""Inputs of the reward network: the features of DESIGN §4."""


def build_torch_network(hidden_size: int) -> torch.nn.Sequential:
    """A float64 `Linear(5, h) → ReLU → Linear(h, h) → ReLU → Linear(h, 1)` network.

    Initialised from torch's global generator: the caller seeds it.
    """
    import torch

    return torch.nn.Sequential(
        torch.nn.Linear(N_FEATURES, hidden_size),
        torch.nn.ReLU(),
        torch.nn.Linear(hidden_size, hidden_size),
        torch.nn.ReLU(),
        torch.nn.Linear(hidden_size, 1),
    ).to(torch.float64)


@dataclass(frozen=True, eq=False)
class RewardNetwork:
    """A trained reward network as numpy float64 weights, with its bound.

    Attributes:
        layers: `((W1, b1), (W2, b2), (W3, b3))` with `W[out, in]` as in torch's Linear.
        shape: how the raw output becomes a reward (the bound, and whether time pays).
    """

    layers: tuple[tuple[np.ndarray, np.ndarray], ...]
    shape: RewardShape

    @property
    def reward_bound(self) -> float:
        """R_max of the `tanh` bound (0 or inf: none)."""
        return self.shape.bound

    def __call__(self, features: np.ndarray) -> np.ndarray:
        """The reward `(n,)` of feature rows `(n, 5)`, in float64."""
        x = np.asarray(features, dtype=np.float64)
        if x.ndim != 2 or x.shape[1] != N_FEATURES:
            raise ValueError(f"features must have shape (n, {N_FEATURES}), got {x.shape}")
        for i, (weight, bias) in enumerate(self.layers):
            x = x @ weight.T + bias
            if i < len(self.layers) - 1:
                x = np.maximum(x, 0.0)
        return self.shape(x[:, 0], terminal_rows(np.asarray(features)))

    def pair_rewards(
        self, first: np.ndarray, second: np.ndarray, mask: np.ndarray
    ) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
        """The rewards of rows built from two parts, for exact Shapley values (DESIGN §7).

        Row k of the returned function's call `(first_index, second_index)` holds
        `first[first_index[k]]` at the columns where `mask` is True and
        `second[second_index[k]]` at the others. The first layer is linear, so it is
        computed once per part (`first @ W1[:, mask].T + b1` and `second @ W1[:, ~mask].T`)
        and a row's pre-activation is the sum of its two parts' rows: no rows are built and
        no K=5 matmul runs per row. Likewise a row is terminal when either part has a zero
        distance. Equal to `self(rows)` up to float rounding (~1e-16).
        """
        (w1, b1), *rest = self.layers
        mask = np.asarray(mask, dtype=bool)
        first_pre = np.asarray(first, np.float64) @ w1[:, mask].T + b1
        second_pre = np.ascontiguousarray(np.asarray(second, np.float64) @ w1[:, ~mask].T)
        first_terminal = _terminal_part(first, np.flatnonzero(mask))
        second_terminal = _terminal_part(second, np.flatnonzero(~mask))
        last_weight, last_bias = rest[-1]

        def evaluate(first_index: np.ndarray, second_index: np.ndarray) -> np.ndarray:
            x = np.take(first_pre, first_index, axis=0)
            x += np.take(second_pre, second_index, axis=0)
            np.maximum(x, 0.0, out=x)
            for weight, bias in rest[:-1]:
                x = x @ weight.T
                x += bias
                np.maximum(x, 0.0, out=x)
            raw = x @ last_weight[0] + last_bias[0]
            terminal = first_terminal[first_index] | second_terminal[second_index]
            return self.shape(raw, terminal)

        return evaluate

    @classmethod
    def from_torch(cls, network: torch.nn.Sequential, shape: RewardShape | float) -> RewardNetwork:
        """Copy a `build_torch_network` network's weights out of torch.

        `shape` may be a bare bound (the paper's `R · tanh` reward)."""
        linears = [m for m in network if hasattr(m, "weight")]
        layers = tuple(
            (
                m.weight.detach().to("cpu").double().numpy().copy(),
                m.bias.detach().to("cpu").double().numpy().copy(),
            )
            for m in linears
        )
        for weight, bias in layers:
            weight.setflags(write=False)
            bias.setflags(write=False)
        return cls(layers=layers, shape=_as_shape(shape))

    def state_dict(self) -> dict[str, list]:
        """The weights as plain nested lists, keyed like torch's `state_dict` (JSON-ready)."""
        state: dict[str, list] = {}
        for i, (weight, bias) in enumerate(self.layers):
            state[f"{2 * i}.weight"] = weight.tolist()
            state[f"{2 * i}.bias"] = bias.tolist()
        return state

    @classmethod
    def from_state_dict(cls, state: dict[str, list], shape: RewardShape | float) -> RewardNetwork:
        """Rebuild from `state_dict()` (e.g. one loaded from a session file)."""
        layers = []
        for i in range(len(state) // 2):
            weight = np.asarray(state[f"{2 * i}.weight"], dtype=np.float64)
            bias = np.asarray(state[f"{2 * i}.bias"], dtype=np.float64)
            if weight.ndim != 2 or bias.shape != (weight.shape[0],):
                raise ValueError(
                    f"layer {i}: weight {weight.shape} and bias {bias.shape} do not fit"
                )
            layers.append((weight, bias))
        return cls(layers=tuple(layers), shape=_as_shape(shape))


def _terminal_part(part: np.ndarray, columns: np.ndarray) -> np.ndarray:
    """Which rows of `part` (the feature `columns` of some rows) already make a row terminal:
    a zero in one of its `TERMINAL_FEATURES` columns."""
    terminal = np.zeros(len(part), dtype=bool)
    for j, column in enumerate(columns):
        if column in TERMINAL_FEATURES:
            terminal |= np.asarray(part)[:, j] == 0
    return terminal


def _as_shape(shape: RewardShape | float) -> RewardShape:
    return shape if isinstance(shape, RewardShape) else RewardShape(bound=float(shape))
