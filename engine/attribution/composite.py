"""The composite rows of all coalitions, each distinct one evaluated once (DESIGN §7).

For coalition S, v(S, x) averages f over composite rows (x_S, b_rest). Across the 30 proper
coalitions many composite rows coincide (on a 16x16 map 2.2M composites hold 1.1M distinct
rows), so each feature value is given an index, each composite row an integer code (the
mixed-radix number of its value indices), and every distinct code is evaluated once.

The reward function is reached through a `PairRewards`: rows given as pairs of parts
(`first` at the `mask` columns, `second` at the others) and index arrays into them. That lets
a reward network evaluate its first layer once per part instead of once per row
(`RewardNetwork.pair_rewards`); `row_pair_rewards` adapts any reward function.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

PairEvaluator = Callable[[np.ndarray, np.ndarray], np.ndarray]
"""evaluate(first_index (n,), second_index (n,)) -> the rewards (n,) of those n rows."""

PairRewards = Callable[[np.ndarray, np.ndarray, np.ndarray], PairEvaluator]
"""prepare(first (a, |mask|), second (b, d - |mask|), mask (d,) bool) -> a `PairEvaluator`.

Row k of the evaluator's call holds first[first_index[k]] at the columns where `mask` is
True and second[second_index[k]] at the others. Preparing once per pair of parts lets an
implementation precompute per-part work (a network's first layer).
"""

MAX_CODE = 1 << 62
"""Codes must stay below this (int64); past it the caller evaluates coalition by coalition."""

DENSE_CODES = 1 << 24
"""Code ranges up to this size are deduplicated with a lookup table, larger ones by sorting."""


def row_pair_rewards(reward_function: Callable[[np.ndarray], np.ndarray]) -> PairRewards:
    """A `PairRewards` for any reward function: builds the rows and calls it."""

    def prepare(first: np.ndarray, second: np.ndarray, mask: np.ndarray) -> PairEvaluator:
        def evaluate(first_index: np.ndarray, second_index: np.ndarray) -> np.ndarray:
            rows = np.empty((len(first_index), len(mask)))
            rows[:, mask] = first[first_index]
            rows[:, ~mask] = second[second_index]
            return reward_function(rows)

        return evaluate

    return prepare


def checked_rewards(out: object, n_rows: int) -> np.ndarray:
    """`out` as a float64 vector of `n_rows` ((n,) or (n, 1) accepted), else ValueError.

    The reward function belongs to another module, so its output shape is checked rather
    than trusted.
    """
    values = np.asarray(out, dtype=np.float64)
    if values.shape not in ((n_rows,), (n_rows, 1)):
        raise ValueError(
            f"reward_function returned shape {values.shape} for {n_rows} rows; expected ({n_rows},)"
        )
    return values.reshape(n_rows)


def evaluate_pairs(
    evaluate: PairEvaluator,
    first_index: np.ndarray,
    second_index: np.ndarray,
    max_batch_rows: int,
) -> np.ndarray:
    """The rewards of all index pairs, in calls of at most `max_batch_rows` rows."""
    out = np.empty(len(first_index))
    for start in range(0, len(first_index), max_batch_rows):
        end = min(len(first_index), start + max_batch_rows)
        out[start:end] = checked_rewards(
            evaluate(first_index[start:end], second_index[start:end]), end - start
        )
    return out


def compact(codes: np.ndarray, size: int) -> tuple[np.ndarray, np.ndarray]:
    """The distinct values of int64 `codes` (all in [0, size)), sorted, and each one's index.

    A lookup table when the range is small (linear time), else `np.unique` (a sort).
    """
    if size > DENSE_CODES:
        distinct, inverse = np.unique(codes, return_inverse=True)
        return distinct, inverse.reshape(-1)
    seen = np.zeros(size, dtype=bool)
    seen[codes] = True
    distinct = np.flatnonzero(seen)
    position = np.empty(size, dtype=np.int32 if len(distinct) < 1 << 31 else np.int64)
    position[distinct] = np.arange(len(distinct))
    return distinct, position[codes]


class ValueGrid:
    """Each column's distinct values, and the mixed-radix codes of rows of value indices.

    Column 0 is the lowest digit: code = sum over c of index_c * strides[c].
    """

    def __init__(self, *tables: np.ndarray) -> None:
        """The grid of the values found in `tables` (each (k, d))."""
        stacked = np.concatenate(tables)
        self.values = [np.unique(stacked[:, c]) for c in range(stacked.shape[1])]
        self.sizes = [len(v) for v in self.values]
        strides, total = [], 1
        for size in self.sizes:
            strides.append(total)
            total *= size  # Python ints: no overflow while deciding whether codes fit
        self.size = total
        self.strides = np.array(strides if total < MAX_CODE else [0] * len(strides), np.int64)

    @property
    def fits(self) -> bool:
        """Whether every code fits in int64 (below `MAX_CODE`)."""
        return self.size < MAX_CODE

    def indices(self, table: np.ndarray) -> np.ndarray:
        """The value index of each entry of `table` (k, d), int64."""
        return np.stack(
            [np.searchsorted(v, table[:, c]) for c, v in enumerate(self.values)], axis=1
        ).astype(np.int64)

    def decode(self, codes: np.ndarray, columns: np.ndarray) -> np.ndarray:
        """The feature values at `columns` of the rows with these codes, float64 (n, |columns|)."""
        return np.stack(
            [self.values[c][(codes // self.strides[c]) % self.sizes[c]] for c in columns], axis=1
        ).reshape(len(codes), len(columns))

    def split(self) -> int:
        """The k in 1..d-1 whose low columns [0, k) and high ones [k, d) span the most even
        ranges, so that both parts of a composite row have few distinct values."""
        best, best_k = None, 1
        for k in range(1, len(self.sizes)):
            low = int(np.prod(self.sizes[:k], dtype=object))
            cost = max(low, self.size // low)
            if best is None or cost < best:
                best, best_k = cost, k
        return best_k


def distinct_code_rewards(
    pair_rewards: PairRewards, grid: ValueGrid, codes: np.ndarray, max_batch_rows: int
) -> tuple[np.ndarray, np.ndarray]:
    """The reward of each distinct code in `codes`, and each code's index among them.

    The distinct rows are split at `grid.split()` into a low part and a high part, each
    deduplicated again, so that a `PairRewards` sees few distinct parts.
    """
    distinct, inverse = compact(codes, grid.size)
    n_features = len(grid.sizes)
    k = grid.split()
    low_range = int(np.prod(grid.sizes[:k], dtype=object))
    low, low_index = compact(distinct % low_range, low_range)
    high, high_index = compact(distinct // low_range, grid.size // low_range)
    mask = np.arange(n_features) < k
    first = grid.decode(low, np.arange(k))
    second = grid.decode(high * low_range, np.arange(k, n_features))
    evaluate = pair_rewards(first, second, mask)
    return evaluate_pairs(evaluate, low_index, high_index, max_batch_rows), inverse
