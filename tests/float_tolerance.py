"""Compare results across machines: what is exact by construction exactly, floats to a tolerance.

Floating-point sums differ in their last bit between CPUs and library builds (BLAS kernels,
vectorised reductions, the order torch adds in), so a figure computed here and on a
researcher's machine can differ by an ulp or two: `0x1.8a06666666653p+4` against `…654p+4`.
What is exact by construction (policies, win counts, outcomes, ids, strings, integers) is
compared exactly; a float is compared to `REL_TOL` relative (and `ABS_TOL` absolute near 0).
"""

from __future__ import annotations

import math
from typing import Any

REL_TOL = 1e-9
"""Relative tolerance for floats: far above last-bit noise, far below any real change."""
ABS_TOL = 1e-12
"""Absolute tolerance, for floats that should be 0 and come out as 1e-17."""


def float_differences(a: Any, b: Any, path: str = "$") -> list[str]:
    """Where two JSON-like values differ beyond the tolerance (empty when they agree).

    Dicts must have the same keys, lists the same length; bools and ints are exact; a float
    meets a float (or an int) within `REL_TOL`/`ABS_TOL`; everything else is compared with ==.
    """
    if isinstance(a, dict) and isinstance(b, dict):
        if a.keys() != b.keys():
            return [f"{path}: keys {sorted(a.keys() ^ b.keys())} in one only"]
        return [d for k in a for d in float_differences(a[k], b[k], f"{path}.{k}")]
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        if len(a) != len(b):
            return [f"{path}: {len(a)} items against {len(b)}"]
        return [
            d
            for i, (x, y) in enumerate(zip(a, b, strict=True))
            for d in float_differences(x, y, f"{path}[{i}]")
        ]
    if isinstance(a, bool) or isinstance(b, bool):
        same = type(a) is type(b) and a == b
        return [] if same else [f"{path}: {a!r} against {b!r}"]
    numbers = (int, float)
    if (
        isinstance(a, numbers)
        and isinstance(b, numbers)
        and not isinstance(a, bool)
        and not isinstance(b, bool)
        and (isinstance(a, float) or isinstance(b, float))
    ):
        if math.isclose(a, b, rel_tol=REL_TOL, abs_tol=ABS_TOL) or (
            math.isnan(a) and math.isnan(b)
        ):
            return []
        return [f"{path}: {a!r} against {b!r}"]
    return [] if a == b else [f"{path}: {a!r} against {b!r}"]
