"""Weighted rank correlation, effect thresholds and weighted statistics (DESIGN §7)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import spearmanr

from engine.attribution import (
    MIN_ABS_DIRECTION,
    MIN_IMPORTANCE_SHARE,
    classify_effect,
    weighted_rank_correlation,
    weighted_ranks,
)
from engine.attribution.summary import negligible_reason, summarise

# x has a tie at 2 (weights 2 and 1); y has a weight-2 row. Expanded (row i repeated w_i
# times): x = 1 2 2 2 3, y = 10 30 30 20 40.
X = np.array([1.0, 2.0, 2.0, 3.0])
Y = np.array([10.0, 30.0, 20.0, 40.0])
W = np.array([1.0, 2.0, 1.0, 1.0])


def test_weighted_ranks_by_hand() -> None:
    # x: 1 takes rank 1; the three copies of 2 take ranks 2, 3, 4 -> 3; 3 takes rank 5.
    np.testing.assert_allclose(weighted_ranks(X, W), [1.0, 3.0, 3.0, 5.0])
    # y: 10 -> 1, 20 -> 2, the two copies of 30 take ranks 3 and 4 -> 3.5, 40 -> 5.
    np.testing.assert_allclose(weighted_ranks(Y, W), [1.0, 3.5, 2.0, 5.0])


def test_weighted_rank_correlation_by_hand() -> None:
    # Expanded rank deviations: dx = -2 0 0 0 2, dy = -2 .5 .5 -1 2:
    # rho = 8 / sqrt(8 * 9.5).
    rho = weighted_rank_correlation(X, Y, W)
    assert rho == pytest.approx(8 / math.sqrt(76), abs=1e-12)
    expanded = spearmanr(np.repeat(X, W.astype(int)), np.repeat(Y, W.astype(int)))
    assert rho == pytest.approx(expanded.statistic, abs=1e-12)


def test_weighted_rank_correlation_matches_expanded_spearman() -> None:
    rng = np.random.default_rng(0)
    for _ in range(20):
        x = rng.integers(0, 4, 12).astype(float)
        y = rng.normal(size=12) + x
        w = rng.integers(1, 5, 12)
        rho = weighted_rank_correlation(x, y, w)
        assert rho == pytest.approx(spearmanr(np.repeat(x, w), np.repeat(y, w)).statistic)
        # Scaling all weights changes nothing.
        assert weighted_rank_correlation(x, y, w * 2.5) == pytest.approx(rho)


def test_weighted_rank_correlation_undefined_cases() -> None:
    assert weighted_rank_correlation(np.ones(4), Y, W) is None
    assert weighted_rank_correlation(X, np.full(4, 7.0), W) is None
    assert weighted_rank_correlation(X[:1], Y[:1], W[:1]) is None
    assert weighted_rank_correlation(X, -Y, W) == pytest.approx(-8 / math.sqrt(76))


def test_thresholds_are_the_design_values() -> None:
    assert MIN_ABS_DIRECTION == 0.2
    assert MIN_IMPORTANCE_SHARE == 0.05


@pytest.mark.parametrize(
    ("direction", "mean_abs", "total", "effect"),
    [
        (0.2, 1.0, 20.0, "rises"),  # |rho| exactly at the threshold counts
        (-0.2, 1.0, 20.0, "falls"),
        (0.19999, 10.0, 20.0, "negligible"),
        (-0.19999, 10.0, 20.0, "negligible"),
        (0.9, 1.0, 20.0, "rises"),  # exactly 5 % of the total counts
        (-0.9, 0.999, 20.0, "negligible"),  # just under 5 %
        (None, 10.0, 20.0, "negligible"),
        (0.9, 0.0, 0.0, "negligible"),  # nothing matters at all
    ],
)
def test_effect_thresholds_at_their_boundaries(
    direction: float | None, mean_abs: float, total: float, effect: str
) -> None:
    assert classify_effect(direction, mean_abs, total) == effect


@pytest.mark.parametrize(
    ("direction", "mean_abs", "total", "reason"),
    [
        (0.1, 10.0, 20.0, "mixed"),  # counts a lot, no clear sign
        (None, 10.0, 20.0, "unclear"),  # counts a lot, the feature did not vary
        (0.9, 0.999, 20.0, "weak"),  # a clear sign, but hardly counts
        (None, 0.5, 20.0, "weak"),
        (0.9, 0.0, 0.0, "weak"),
    ],
)
def test_why_a_negligible_feature_is_negligible(
    direction: float | None, mean_abs: float, total: float, reason: str
) -> None:
    assert classify_effect(direction, mean_abs, total) == "negligible"
    assert negligible_reason(direction, mean_abs, total) == reason


def test_summary_statistics_are_visit_weighted() -> None:
    rng = np.random.default_rng(4)
    values = rng.normal(size=(6, 5))
    data = rng.normal(size=(6, 5))
    counts = np.array([1, 3, 2, 1, 4, 1])
    names = ("a", "b", "c", "d", "e")
    summary = summarise(values, data, counts.astype(float), names)
    expanded = np.repeat(values, counts, axis=0)
    for i, item in enumerate(summary):
        assert item.name == names[i]
        assert item.mean == pytest.approx(expanded[:, i].mean())
        assert item.std == pytest.approx(expanded[:, i].std())
        assert item.mean_abs == pytest.approx(np.abs(expanded[:, i]).mean())
