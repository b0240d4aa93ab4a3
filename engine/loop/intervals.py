"""Intervals for experiment figures (DESIGN §11, §13): a figure over seeds carries its 95%
interval, and a comparison of two conditions is paired by seed.

A percentile bootstrap, seeded, so that a printed interval is the same on every machine; with
10 seeds it is what the loop's targets are stated in ("the paired 95% bootstrap interval of
explained − none over the seeds lies above 0").
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

RESAMPLES = 10_000
"""Bootstrap resamples per interval."""


@dataclass(frozen=True)
class Interval:
    """A mean over `n` values and its `level` bootstrap interval [low, high]."""

    mean: float
    low: float
    high: float
    n: int
    level: float = 0.95

    def __str__(self) -> str:
        return f"{self.mean:.2f} [{self.low:.2f}, {self.high:.2f}]"


def bootstrap_interval(
    values: Sequence[float], *, level: float = 0.95, resamples: int = RESAMPLES, seed: int = 0
) -> Interval:
    """The mean of `values` with its percentile bootstrap interval (deterministic for `seed`).

    One value gives a zero-width interval at that value (there is nothing to resample).
    """
    data = np.asarray(values, dtype=np.float64)
    if data.ndim != 1 or len(data) == 0:
        raise ValueError("give at least one value")
    if not 0 < level < 1:
        raise ValueError(f"level must be between 0 and 1, got {level!r}")
    mean = float(data.mean())
    if len(data) == 1:
        return Interval(mean, mean, mean, 1, level)
    rng = np.random.default_rng(seed)
    means = data[rng.integers(0, len(data), size=(resamples, len(data)))].mean(axis=1)
    tail = (1 - level) / 2
    low, high = np.quantile(means, [tail, 1 - tail])
    return Interval(mean, float(low), float(high), len(data), level)


def cell_values(
    rows: Iterable[Mapping[str, Any]], key: str, *, condition: str | None = None
) -> dict[tuple[float, int], dict[int, float]]:
    """`key` per (slip, round) and seed, from experiment rows (one condition, or all)."""
    out: dict[tuple[float, int], dict[int, float]] = {}
    for row in rows:
        if condition is not None and row.get("condition") != condition:
            continue
        cell = out.setdefault((float(row["slip"]), int(row["round"])), {})
        cell[int(row["seed"])] = float(row[key])
    return out


def paired_difference(
    rows: Sequence[Mapping[str, Any]], first: str, second: str, *, key: str = "win_rate"
) -> dict[tuple[float, int], Interval]:
    """Per (slip, round): the mean of `first − second` over the seeds both ran, with its
    paired bootstrap interval (the same seed is the same naive start in both conditions)."""
    a = cell_values(rows, key, condition=first)
    b = cell_values(rows, key, condition=second)
    out: dict[tuple[float, int], Interval] = {}
    for cell in sorted(set(a) & set(b)):
        seeds = sorted(set(a[cell]) & set(b[cell]))
        if seeds:
            out[cell] = bootstrap_interval([a[cell][s] - b[cell][s] for s in seeds])
    return out
