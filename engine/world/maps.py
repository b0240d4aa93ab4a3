"""Wumpus World maps: string grids with a monster track (DESIGN §3).

Maps are plain string grids as in Gymnasium's FrozenLake (`S` start, `F` frozen, `H` hole,
`G` goal); the monster's track is a set of free cells it walks on. The 4x4 and 8x8 maps are
fixed; larger square maps ("16x16", "32x32", ...) are generated from a seed so that cost
growth can be measured on solvable worlds. Which names are maps is `map_names`' rule.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from functools import cache

import numpy as np

from engine.world.map_names import MAX_GENERATED_SIZE, MIN_GENERATED_SIZE, parse_map_name
from engine.world.map_names import known_map_names as known_map_names  # kept importable here

MAP_4X4 = ("SFFF", "FHFH", "FFFH", "HFFG")
TRACK_4X4 = ((0, 2), (1, 2), (2, 2), (2, 1), (2, 0))

MAP_8X8 = (
    "SFFFFFFF",
    "FFFFFFFF",
    "FFFHFFFF",
    "FFFFFHFF",
    "FFFHFFFF",
    "FHHFFFHF",
    "FHFFHFHF",
    "FFFHFFFG",
)
TRACK_8X8 = ((1, 2), (1, 3), (1, 4), (1, 5), (1, 6), (0, 4), (2, 4), (3, 4), (4, 4))


@dataclass(frozen=True)
class WorldMap:
    """A grid with its start, goal, holes and monster track; cells are `row * ncol + col`.

    Immutable and hashable so models built from it can be cached.
    """

    name: str
    rows: tuple[str, ...]
    track: tuple[int, ...]
    nrow: int = field(init=False)
    ncol: int = field(init=False)
    start: int = field(init=False)
    goal: int = field(init=False)
    holes: frozenset[int] = field(init=False)

    def __post_init__(self) -> None:
        nrow, ncol = len(self.rows), len(self.rows[0]) if self.rows else 0
        if nrow == 0 or any(len(r) != ncol for r in self.rows):
            raise ValueError(f"map {self.name!r}: rows must be non-empty and of equal length")
        flat = "".join(self.rows)
        if set(flat) - set("SFHG"):
            raise ValueError(f"map {self.name!r}: only the letters S, F, H, G are allowed")
        if flat.count("S") != 1 or flat.count("G") != 1:
            raise ValueError(f"map {self.name!r}: needs exactly one S and one G")
        object.__setattr__(self, "nrow", nrow)
        object.__setattr__(self, "ncol", ncol)
        object.__setattr__(self, "start", flat.index("S"))
        object.__setattr__(self, "goal", flat.index("G"))
        object.__setattr__(self, "holes", frozenset(i for i, c in enumerate(flat) if c == "H"))
        if not self.track:
            raise ValueError(f"map {self.name!r}: the monster track is empty")
        bad = [c for c in self.track if not 0 <= c < len(flat) or flat[c] != "F"]
        if bad:
            raise ValueError(f"map {self.name!r}: track cells {bad} are not free cells")
        if len(set(self.track)) != len(self.track):
            raise ValueError(f"map {self.name!r}: track cells repeat")
        lonely = [c for c in self.track if not self.track_neighbours[c]]
        if len(self.track) > 1 and lonely:
            raise ValueError(f"map {self.name!r}: track cells {lonely} have no track neighbour")

    @property
    def ncells(self) -> int:
        """Number of grid cells."""
        return self.nrow * self.ncol

    def cell(self, row: int, col: int) -> int:
        """The cell index of (row, col)."""
        return row * self.ncol + col

    def row_col(self, cell: int) -> tuple[int, int]:
        """The (row, col) of a cell index."""
        row, col = divmod(int(cell), self.ncol)
        return row, col

    def letter(self, cell: int) -> str:
        """The map letter of a cell: S, F, H or G."""
        row, col = self.row_col(cell)
        return self.rows[row][col]

    @property
    def track_neighbours(self) -> dict[int, tuple[int, ...]]:
        """For each track cell, the track cells at Manhattan distance 1 (sorted)."""
        return _track_neighbours(self)

    def manhattan(self, a: int, b: int) -> int:
        """Manhattan distance between two cells."""
        (ra, ca), (rb, cb) = self.row_col(a), self.row_col(b)
        return abs(ra - rb) + abs(ca - cb)


@cache
def _track_neighbours(world_map: WorldMap) -> dict[int, tuple[int, ...]]:
    track = set(world_map.track)
    return {
        c: tuple(sorted(o for o in track if world_map.manhattan(c, o) == 1))
        for c in world_map.track
    }


def _cells(rows: tuple[str, ...], coords: tuple[tuple[int, int], ...]) -> tuple[int, ...]:
    ncol = len(rows[0])
    return tuple(r * ncol + c for r, c in coords)


@cache
def get_world_map(map_name: str, map_seed: int = 0) -> WorldMap:
    """The map called `map_name`: '4x4', '8x8', or a generated square 'NxN' (seeded).

    Raises ValueError naming the accepted names for anything else (`parse_map_name`).
    """
    size, _ = parse_map_name(map_name)
    if map_name == "4x4":
        return WorldMap("4x4", MAP_4X4, _cells(MAP_4X4, TRACK_4X4))
    if map_name == "8x8":
        return WorldMap("8x8", MAP_8X8, _cells(MAP_8X8, TRACK_8X8))
    return generate_map(size, seed=map_seed)


def _plus_track(size: int) -> list[tuple[int, int]]:
    mid = size // 2
    arm = 2
    cells = [(mid, mid)]
    for d in range(1, arm + 1):
        cells += [(mid - d, mid), (mid + d, mid), (mid, mid - d), (mid, mid + d)]
    return cells


def _solvable(grid: list[list[str]]) -> bool:
    size = len(grid)
    seen = {(0, 0)}
    queue = deque([(0, 0)])
    while queue:
        r, c = queue.popleft()
        if (r, c) == (size - 1, size - 1):
            return True
        for dr, dc in ((0, -1), (1, 0), (0, 1), (-1, 0)):
            nr, nc = r + dr, c + dc
            inside = 0 <= nr < size and 0 <= nc < size
            if inside and (nr, nc) not in seen and grid[nr][nc] != "H":
                seen.add((nr, nc))
                queue.append((nr, nc))
    return False


def generate_map(size: int, *, seed: int = 0, hole_probability: float = 0.15) -> WorldMap:
    """A seeded, solvable `size x size` map with a 9-cell plus-shaped track near its middle.

    Start top-left, goal bottom-right, holes drawn independently; redrawn until a path from
    start to goal exists (track cells are kept free).
    """
    if not MIN_GENERATED_SIZE <= size <= MAX_GENERATED_SIZE:
        raise ValueError(
            f"generated maps need {MIN_GENERATED_SIZE} <= size <= {MAX_GENERATED_SIZE}"
        )
    rng = np.random.default_rng(seed)
    track = _plus_track(size)
    while True:
        grid = [
            ["H" if rng.random() < hole_probability else "F" for _ in range(size)]
            for _ in range(size)
        ]
        for r, c in track:
            grid[r][c] = "F"
        grid[0][0], grid[size - 1][size - 1] = "S", "G"
        if _solvable(grid):
            rows = tuple("".join(row) for row in grid)
            return WorldMap(f"{size}x{size}", rows, _cells(rows, tuple(track)))
