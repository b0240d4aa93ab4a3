"""`attribute_reward`: a round's Shapley values of the learned reward, and their summary.

The round pipeline calls this once per round (DESIGN §7): background = every non-absorbing
joint state's features, rows = the distinct states the round's demonstrations visited, and
weights = their visit counts. The result keeps the per-row values (for distribution plots
across rounds) and converts to a `shap.Explanation` so that shap's plots draw it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np
from numpy.typing import ArrayLike

from engine.attribution.composite import PairRewards
from engine.attribution.shapley import (
    DEFAULT_MAX_BATCH_ROWS,
    RewardFunction,
    direct_shapley_values,
    shap_exact_values,
)
from engine.attribution.summary import summarise
from engine.attribution.types import FeatureSummary
from engine.features import FEATURE_NAMES

if TYPE_CHECKING:
    import shap

Method = Literal["direct", "shap"]
"""How the Shapley values are computed; both give the same exact numbers."""


@dataclass(frozen=True, eq=False)
class Attribution:
    """Exact Shapley values of the learned reward at a round's visited states, with a summary.

    Arrays are read-only so that the frozen record cannot be changed behind its summary.
    `values[i, j]` is feature j's contribution at row i; each row sums to
    f(data[i]) - base_value. `row_states` are the joint state ids of the rows, when known.
    """

    values: np.ndarray
    """Shapley values, float64 (m, d)."""
    base_value: float
    """E f over the background: the reward of an average state."""
    data: np.ndarray
    """The explained rows' feature values, float64 (m, d)."""
    weights: np.ndarray
    """Each row's weight in the summary (its visit count), float64 (m,)."""
    feature_names: tuple[str, ...]
    """The d feature names, in column order."""
    summary: tuple[FeatureSummary, ...]
    """One summary per feature, in column order."""
    row_states: np.ndarray | None = None
    """Joint state id of each row, int64 (m,), or None."""

    def feature(self, name: str) -> FeatureSummary:
        """The summary of the feature called `name` (ValueError if there is none)."""
        for item in self.summary:
            if item.name == name:
                return item
        raise ValueError(f"no feature named {name!r}; features are {self.feature_names}")

    def to_shap_explanation(self, *, weighted: bool = False) -> shap.Explanation:
        """The values as a `shap.Explanation`, so that `shap.plots.*` draw them.

        The rows are the distinct visited states, and shap has no sample weights: its bar and
        beeswarm plots weigh every state once, so their mean |phi| differs from the
        `summary` (and the app), which weighs each state by its visit count. Pass
        `weighted=True` to repeat each row `weights[i]` times (visit counts are whole
        numbers): `shap.plots.bar` then shows exactly `summary`'s mean |phi|. With other
        weights, use them directly, e.g. `np.average(abs(values), weights=weights, axis=0)`.
        `instance_names` are the rows' joint state ids when known.

        shap is imported here, not at module level, to keep `import engine` fast.
        """
        import shap

        index = np.arange(len(self.values))
        if weighted:
            counts = np.rint(self.weights)
            if not np.allclose(counts, self.weights) or (counts < 1).any():
                raise ValueError(
                    "weighted=True repeats rows by their visit counts, which must be whole "
                    "numbers >= 1; weigh these rows with np.average(..., weights=weights)"
                )
            index = np.repeat(index, counts.astype(np.int64))
        names = None if self.row_states is None else [f"s{s}" for s in self.row_states[index]]
        return shap.Explanation(
            values=self.values[index].copy(),
            base_values=np.full(len(index), self.base_value),
            data=self.data[index].copy(),
            feature_names=list(self.feature_names),
            instance_names=names,
        )


def _as_matrix(name: str, array: ArrayLike, n_features: int) -> np.ndarray:
    """`array` as a finite float64 (k, n_features) matrix with k >= 1, else ValueError."""
    matrix = np.asarray(array, dtype=np.float64)
    if matrix.ndim != 2 or matrix.shape[1] != n_features or len(matrix) == 0:
        raise ValueError(f"{name} must have shape (k >= 1, {n_features}); got {matrix.shape}")
    if not np.isfinite(matrix).all():
        raise ValueError(f"{name} holds non-finite values")
    return matrix


def _read_only(array: np.ndarray) -> np.ndarray:
    """A read-only copy of `array`."""
    copy = np.array(array)
    copy.setflags(write=False)
    return copy


def attribute_reward(
    reward_function: RewardFunction,
    background: ArrayLike,
    rows: ArrayLike,
    weights: ArrayLike,
    *,
    feature_names: Sequence[str] = FEATURE_NAMES,
    method: Method = "direct",
    row_states: ArrayLike | None = None,
    max_batch_rows: int = DEFAULT_MAX_BATCH_ROWS,
    pair_rewards: PairRewards | None = None,
) -> Attribution:
    """Exact interventional Shapley values of `reward_function` at `rows`, and their summary.

    `reward_function` maps float64 features (n, d) to rewards (n,); `background` (n, d) is
    every non-absorbing joint state; `rows` (m, d) the distinct visited states and `weights`
    (m,) their visit counts (positive). All 2**d coalitions are evaluated, in float64:
    `method="direct"` in numpy (fast, no numba compile), `"shap"` with shap's exact explainer
    (the reference; about 5 s on its first call in a process). `max_batch_rows` bounds the
    rows passed to the reward function in one call (direct method only). `pair_rewards`
    evaluates the same function from parts of rows (direct method only): pass
    `network.pair_rewards` for a `RewardNetwork`, whose first layer then runs once per part
    rather than once per composite row; the values are the same to rounding.
    """
    names = tuple(feature_names)
    n_features = len(names)
    if n_features == 0 or len(set(names)) != n_features:
        raise ValueError(f"feature_names must be distinct and non-empty; got {names}")
    bg = _as_matrix("background", background, n_features)
    data = _as_matrix("rows", rows, n_features)
    w = np.asarray(weights, dtype=np.float64)
    if w.shape != (len(data),):
        raise ValueError(f"weights must have shape ({len(data)},) like rows; got {w.shape}")
    if not (np.isfinite(w).all() and (w > 0).all()):
        raise ValueError("weights must be finite and positive (visit counts)")
    states = None
    if row_states is not None:
        states = np.asarray(row_states, dtype=np.int64)
        if states.shape != (len(data),):
            raise ValueError(
                f"row_states must have shape ({len(data)},) like rows; got {states.shape}"
            )
    if max_batch_rows < 1:
        raise ValueError(f"max_batch_rows must be at least 1; got {max_batch_rows}")

    if method == "direct":
        values, base_value = direct_shapley_values(
            reward_function, bg, data, max_batch_rows=max_batch_rows, pair_rewards=pair_rewards
        )
    elif method == "shap":
        values, base_value = shap_exact_values(reward_function, bg, data)
    else:
        raise ValueError(f"method must be 'direct' or 'shap'; got {method!r}")

    return Attribution(
        values=_read_only(values),
        base_value=base_value,
        data=_read_only(data),
        weights=_read_only(w),
        feature_names=names,
        summary=summarise(values, data, w, names),
        row_states=None if states is None else _read_only(states),
    )
