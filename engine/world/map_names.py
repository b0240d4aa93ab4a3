"""Which names are maps (DESIGN §3): the one rule, shared by the world and session files.

'4x4' and '8x8' are the fixed maps; 'NxN' with 5 <= N <= 64 (N written without leading
zeros) is a generated square map. Session files check a map name with this rule when they
load, so a name loads exactly when the world can build it. Plain `re`, no numpy or pydantic:
checking a name must stay cheap.
"""

from __future__ import annotations

import re

FIXED_MAPS: dict[str, tuple[int, int]] = {"4x4": (4, 4), "8x8": (8, 8)}
"""The fixed maps' names and their (rows, columns)."""

MIN_GENERATED_SIZE = 5
MAX_GENERATED_SIZE = 64

_GENERATED = re.compile(r"([1-9][0-9]*)x\1", re.ASCII)


def known_map_names() -> str:
    """A human-readable list of the accepted map names, for error messages."""
    return f"'4x4', '8x8', or 'NxN' with {MIN_GENERATED_SIZE} <= N <= {MAX_GENERATED_SIZE}"


def parse_map_name(name: object) -> tuple[int, int]:
    """The (rows, columns) of the map called `name` ('4x4' → (4, 4), '16x16' → (16, 16)).

    Raises ValueError naming the accepted names for anything else ('3x7', '4x5', '65x65',
    '05x05', a non-string).
    """
    if isinstance(name, str):
        if name in FIXED_MAPS:
            return FIXED_MAPS[name]
        match = _GENERATED.fullmatch(name)
        if match and MIN_GENERATED_SIZE <= int(match.group(1)) <= MAX_GENERATED_SIZE:
            size = int(match.group(1))
            return size, size
    raise ValueError(f"unknown map name {name!r}: use {known_map_names()}")
