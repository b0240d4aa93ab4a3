"""Per-feature summary of Shapley values: weighted statistics, direction and effect (DESIGN §7).

Direction is a visit-weighted rank correlation between a feature's value and its Shapley
value, because the sign of the mean only says whether visited states score above the
background average, not whether reward rises or falls as the feature grows.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import numpy as np

from engine.attribution.types import Effect, FeatureSummary

MIN_ABS_DIRECTION = 0.2
"""|rho| below this is `negligible`: too weak a monotone trend to tell a user about."""

MIN_IMPORTANCE_SHARE = 0.05
"""A feature whose mean |phi| is under this share of the features' total is `negligible`."""

TIE_TOLERANCE = 1e-9
"""Grid, as a share of a feature's largest |phi|, its Shapley values are rounded to for ranking.

Rows with equal feature values often have Shapley values equal up to rounding (about 1e-16
from summing 32 coalition values), and those would otherwise break ties at random: a reward
exactly linear in a feature measured rho = 0.97 instead of 1. Rounding here changes
only ranks, never the reported values.
"""


def snap_ties(values: np.ndarray) -> np.ndarray:
    """`values` rounded to a grid of TIE_TOLERANCE times their largest magnitude."""
    scale = float(np.abs(values).max(initial=0.0)) * TIE_TOLERANCE
    if scale == 0.0:
        return values
    return np.round(values / scale) * scale


def weighted_ranks(values: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Mid-ranks of `values` when row i counts `weights[i]` times, ties averaged.

    A value's rank is the weight of the smaller values plus (its group's weight + 1) / 2, so
    with integer weights it is the average rank its copies would get in the expanded data.
    """
    order = np.argsort(values, kind="stable")
    distinct, inverse = np.unique(values[order], return_inverse=True)
    group_weight = np.bincount(inverse, weights=weights[order], minlength=len(distinct))
    below = np.cumsum(group_weight) - group_weight
    ranks = np.empty(len(values))
    ranks[order] = (below + (group_weight + 1.0) / 2.0)[inverse]
    return ranks


def weighted_rank_correlation(x: np.ndarray, y: np.ndarray, weights: np.ndarray) -> float | None:
    """Weighted Spearman rho of `x` and `y`: the weighted Pearson correlation of weighted ranks.

    With integer weights it equals Spearman's rho on the data with row i repeated weights[i]
    times. None when it is undefined: fewer than two rows, or x or y constant.
    """
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    weights = np.asarray(weights, dtype=np.float64)
    if len(x) < 2 or np.ptp(x) == 0.0 or np.ptp(y) == 0.0:
        return None
    rx = weighted_ranks(x, weights)
    ry = weighted_ranks(y, weights)
    total = weights.sum()
    dx = rx - weights @ rx / total
    dy = ry - weights @ ry / total
    denominator = np.sqrt((weights @ (dx * dx)) * (weights @ (dy * dy)))
    if denominator == 0.0:
        return None
    return float(np.clip(weights @ (dx * dy) / denominator, -1.0, 1.0))


def classify_effect(direction: float | None, mean_abs: float, total_mean_abs: float) -> Effect:
    """Read a feature's effect from its direction and importance with the §7 thresholds.

    `negligible` when rho is undefined, |rho| < MIN_ABS_DIRECTION, or mean |phi| is under
    MIN_IMPORTANCE_SHARE of `total_mean_abs` (the five features' total); else the sign of rho.
    Values exactly at a threshold are not negligible.
    """
    if direction is None or abs(direction) < MIN_ABS_DIRECTION:
        return "negligible"
    if total_mean_abs <= 0.0 or mean_abs / total_mean_abs < MIN_IMPORTANCE_SHARE:
        return "negligible"
    return "rises" if direction > 0 else "falls"


NegligibleReason = Literal["weak", "unclear", "mixed"]
"""Why a feature is `negligible`: too little importance; no direction because the feature did
not vary over the visited states (rho undefined); or its reward rises and falls (|rho| small)."""


def negligible_reason(
    direction: float | None, mean_abs: float, total_mean_abs: float
) -> NegligibleReason:
    """Why a `negligible` feature is so, for the explanation and the chart to say alike.

    Importance is checked first: a feature that hardly counts is `weak` whatever its sign.
    """
    if total_mean_abs <= 0.0 or mean_abs / total_mean_abs < MIN_IMPORTANCE_SHARE:
        return "weak"
    return "unclear" if direction is None else "mixed"


def summarise(
    values: np.ndarray, data: np.ndarray, weights: np.ndarray, feature_names: Sequence[str]
) -> tuple[FeatureSummary, ...]:
    """One `FeatureSummary` per feature of Shapley `values` (m, d) at `data` (m, d).

    Mean, standard deviation and mean |phi| are visit-weighted (`weights` (m,)), so a state
    visited in every demonstration counts as often as it was visited. Direction ranks the
    Shapley values with rounding noise snapped to ties (`snap_ties`).
    """
    w = weights / weights.sum()
    means = w @ values
    stds = np.sqrt(np.maximum(w @ (values - means) ** 2, 0.0))
    mean_abs = w @ np.abs(values)
    total = float(mean_abs.sum())
    summary = []
    for i, name in enumerate(feature_names):
        direction = weighted_rank_correlation(data[:, i], snap_ties(values[:, i]), weights)
        summary.append(
            FeatureSummary(
                name=name,
                mean=float(means[i]),
                std=float(stds[i]),
                mean_abs=float(mean_abs[i]),
                direction=direction,
                effect=classify_effect(direction, float(mean_abs[i]), total),
            )
        )
    return tuple(summary)
