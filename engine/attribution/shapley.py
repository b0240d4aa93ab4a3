"""Exact interventional Shapley values of a reward function over all feature coalitions.

Two implementations of the same numbers (DESIGN §7): `direct_shapley_values`, a numpy
computation of every coalition's value in few batched calls of the reward function, and
`shap_exact_values`, shap's exact explainer. The direct one exists because shap's exact path
compiles with numba on its first call in every process (about 5 s); tests hold the two equal.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from math import factorial

import numpy as np

from engine.attribution.composite import (
    PairRewards,
    ValueGrid,
    checked_rewards,
    distinct_code_rewards,
    evaluate_pairs,
    row_pair_rewards,
)

RewardFunction = Callable[[np.ndarray], np.ndarray]
"""The learned reward as a numpy function: float64 features (n, d) -> rewards (n,)."""

DEFAULT_MAX_BATCH_ROWS = 8192
"""Most composite rows passed to the reward function in one call.

Bounds memory on any map, and is also the fast size: a 5->64->64->1 float64 torch net on
one thread ran 96,000 rows in 8,192-row calls in 27 ms but in one call in 99 ms (its 49 MB
activations fall out of cache), while 8,192 rows still amortise the per-call overhead.
"""


def evaluate_reward(reward_function: RewardFunction, x: np.ndarray) -> np.ndarray:
    """Call `reward_function` on `x` and return its output as a float64 vector of len(x).

    The reward function belongs to another module, so its output shape is checked here
    ((n,) or (n, 1) are accepted) rather than trusted.
    """
    return checked_rewards(reward_function(x), len(x))


def coalition_masks(n_features: int) -> np.ndarray:
    """All 2**d coalitions as a bool array (2**d, d); coalition k holds feature i iff bit i of k.

    Bit order makes `k | (1 << i)` the coalition k with feature i added, which is how
    `shapley_weights` pairs coalitions.
    """
    k = np.arange(1 << n_features)[:, None]
    return ((k >> np.arange(n_features)[None, :]) & 1).astype(bool)


def shapley_weights(n_features: int) -> np.ndarray:
    """The matrix W (2**d, d) with phi = v @ W, for coalition values v (m, 2**d).

    phi_i = sum over S not holding i of |S|! (d - |S| - 1)! / d! * (v(S + i) - v(S)), the
    Shapley value written as one linear map so that all rows are reduced in one product.
    """
    masks = coalition_masks(n_features)
    sizes = masks.sum(axis=1)
    weights = np.zeros((1 << n_features, n_features))
    total = factorial(n_features)
    for k in range(1 << n_features):
        for i in range(n_features):
            if masks[k, i]:
                continue
            w = factorial(sizes[k]) * factorial(n_features - sizes[k] - 1) / total
            weights[k | (1 << i), i] += w
            weights[k, i] -= w
    return weights


@dataclass(frozen=True)
class _CoalitionBlock:
    """The distinct composite rows of one coalition S: present part x_S times absent part b_rest.

    v(S, x) = mean over background b of f(x_S, b_rest) depends on x only through x_S and on b
    only through b_rest, so explained rows that agree on S and background rows that agree on
    the rest give the same composite row. Parts are held as value indices of a `ValueGrid`.
    """

    mask: np.ndarray
    """Which features are present (taken from the explained row), bool (d,)."""
    present: np.ndarray
    """Distinct value indices of the explained rows' present features, int64 (p, |S|)."""
    row_to_present: np.ndarray
    """For each explained row, its index into `present` (m,)."""
    absent: np.ndarray
    """Distinct value indices of the background's absent features, int64 (u, d - |S|)."""
    counts: np.ndarray
    """How many background rows share each `absent` value, float64 (u,)."""


def _distinct(
    table: np.ndarray, columns: np.ndarray, strides: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Distinct rows of `table[:, columns]` (int64), each row's index among them, and counts.

    With `strides` (the grid's codes fit int64) the rows are told apart by their codes, a
    1-D sort; else by `np.unique(axis=0)`, several times slower.
    """
    part = table[:, columns]
    if strides is None:
        values, inverse, counts = np.unique(part, axis=0, return_inverse=True, return_counts=True)
        return values, inverse.reshape(-1), counts.astype(np.float64)
    _, first, inverse, counts = np.unique(
        part @ strides[columns], return_index=True, return_inverse=True, return_counts=True
    )
    return part[first], inverse.reshape(-1), counts.astype(np.float64)


def _coalition_blocks(
    background: np.ndarray, rows: np.ndarray, masks: np.ndarray, strides: np.ndarray | None
) -> list[_CoalitionBlock]:
    """One `_CoalitionBlock` per coalition in `masks`, for index tables `rows` and `background`."""
    blocks = []
    for mask in masks:
        present, row_to_present, _ = _distinct(rows, mask, strides)
        absent, _, counts = _distinct(background, ~mask, strides)
        blocks.append(_CoalitionBlock(mask, present, row_to_present, absent, counts))
    return blocks


def _shared_block_rewards(
    pair_rewards: PairRewards, grid: ValueGrid, blocks: list[_CoalitionBlock], max_batch_rows: int
) -> list[np.ndarray]:
    """f at every composite row of every block (p, u), each distinct row evaluated once."""
    codes = [
        ((b.present @ grid.strides[b.mask])[:, None] + (b.absent @ grid.strides[~b.mask])[None, :])
        for b in blocks
    ]
    rewards, inverse = distinct_code_rewards(
        pair_rewards, grid, np.concatenate([c.reshape(-1) for c in codes]), max_batch_rows
    )
    out, offset = [], 0
    for c in codes:
        out.append(rewards[inverse[offset : offset + c.size]].reshape(c.shape))
        offset += c.size
    return out


def _block_rewards(
    pair_rewards: PairRewards, grid: ValueGrid, block: _CoalitionBlock, max_batch_rows: int
) -> np.ndarray:
    """f at the composite rows of one block (p, u): when codes would overflow int64."""
    present_columns, absent_columns = np.flatnonzero(block.mask), np.flatnonzero(~block.mask)
    present = np.stack(
        [grid.values[c][block.present[:, j]] for j, c in enumerate(present_columns)], axis=1
    )
    absent = np.stack(
        [grid.values[c][block.absent[:, j]] for j, c in enumerate(absent_columns)], axis=1
    )
    p, u = len(present), len(absent)
    evaluate = pair_rewards(present, absent, block.mask)
    first, second = np.repeat(np.arange(p), u), np.tile(np.arange(u), p)
    return evaluate_pairs(evaluate, first, second, max_batch_rows).reshape(p, u)


def direct_shapley_values(
    reward_function: RewardFunction,
    background: np.ndarray,
    rows: np.ndarray,
    *,
    max_batch_rows: int = DEFAULT_MAX_BATCH_ROWS,
    pair_rewards: PairRewards | None = None,
) -> tuple[np.ndarray, float]:
    """Exact interventional Shapley values of `rows` (m, d) against `background` (n, d).

    Returns (values (m, d), base value E f over the background). For each row x and
    coalition S, v(S, x) = mean over background b of f(x_S, b_rest); the empty coalition is
    the base value and the full one f(x). The distinct composite rows of all other
    coalitions (each evaluated once, however many coalitions share it) go to the reward
    function in calls of at most `max_batch_rows` rows: through `pair_rewards` when given
    (the same function evaluated from parts, e.g. `RewardNetwork.pair_rewards`, faster),
    else by building the rows for `reward_function`.
    """
    n_features = rows.shape[1]
    masks = coalition_masks(n_features)
    full = (1 << n_features) - 1
    coalition_values = np.empty((len(rows), 1 << n_features))
    base_value = float(evaluate_reward(reward_function, background).mean())
    coalition_values[:, 0] = base_value
    coalition_values[:, full] = evaluate_reward(reward_function, rows)

    pairs = pair_rewards if pair_rewards is not None else row_pair_rewards(reward_function)
    grid = ValueGrid(background, rows)
    strides = grid.strides if grid.fits else None
    blocks = _coalition_blocks(grid.indices(background), grid.indices(rows), masks[1:full], strides)
    if grid.fits:
        block_rewards = _shared_block_rewards(pairs, grid, blocks, max_batch_rows)
    else:
        block_rewards = [_block_rewards(pairs, grid, b, max_batch_rows) for b in blocks]
    for k, (block, f) in enumerate(zip(blocks, block_rewards, strict=True)):
        present_values = f @ block.counts / len(background)
        coalition_values[:, k + 1] = present_values[block.row_to_present]
    return coalition_values @ shapley_weights(n_features), base_value


def shap_exact_values(
    reward_function: RewardFunction, background: np.ndarray, rows: np.ndarray
) -> tuple[np.ndarray, float]:
    """The same values from `shap`'s exact explainer: returns (values (m, d), base value).

    `max_samples=len(background)` keeps the whole background (shap's default of 100 silently
    subsamples larger maps); `silent=True` keeps its progress bar off the TUI's stderr. shap
    is imported here so that `import engine` stays fast.
    """
    import shap

    def model(x: np.ndarray) -> np.ndarray:
        return evaluate_reward(reward_function, np.asarray(x, dtype=np.float64))

    masker = shap.maskers.Independent(background, max_samples=len(background))
    explainer = shap.Explainer(model, masker, algorithm="exact")
    explanation = explainer(rows, silent=True)
    values = np.asarray(explanation.values, dtype=np.float64)
    base_values = np.asarray(explanation.base_values, dtype=np.float64).reshape(-1)
    return values, float(base_values[0])
