"""Hole advice the map allows (DESIGN §8): worded from the map's geometry.

"Keep a cell between you and the holes" cannot be followed on the 4x4 map: every route from
the start to the goal passes next to a hole. So the advice is chosen by what the map offers:
a shortest route that never passes next to a hole, only a longer one, or none at all (then:
step past the holes, never into one). Start and goal do not count as passing: a game begins
on the one and ends on the other.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from functools import lru_cache
from typing import Literal

from engine.world import WorldConfig
from engine.world.maps import WorldMap

HoleRoute = Literal["clear_shortest", "clear_longer", "none"]
"""Whether a route that never passes next to a hole exists, and whether it is a shortest one."""


def _steps(world_map: WorldMap, allowed: Callable[[int], bool]) -> int | None:
    """Fewest moves from start to goal over cells `allowed` (the goal always is), or None."""
    seen = {world_map.start: 0}
    queue = deque([world_map.start])
    while queue:
        cell = queue.popleft()
        if cell == world_map.goal:
            return seen[cell]
        row, col = world_map.row_col(cell)
        for dr, dc in ((0, -1), (1, 0), (0, 1), (-1, 0)):
            r, c = row + dr, col + dc
            if not (0 <= r < world_map.nrow and 0 <= c < world_map.ncol):
                continue
            nxt = world_map.cell(r, c)
            if nxt in seen or (nxt != world_map.goal and not allowed(nxt)):
                continue
            seen[nxt] = seen[cell] + 1
            queue.append(nxt)
    return None


def _next_to_hole(world_map: WorldMap, cell: int) -> bool:
    """The cell shares a side with a hole."""
    return any(world_map.manhattan(cell, hole) == 1 for hole in world_map.holes)


def route_of(world_map: WorldMap) -> HoleRoute:
    """What the map allows: a shortest route clear of the holes' sides, a longer one, none."""
    shortest = _steps(world_map, lambda cell: cell not in world_map.holes)
    clear = _steps(
        world_map,
        lambda cell: cell not in world_map.holes and not _next_to_hole(world_map, cell),
    )
    if clear is None or shortest is None:
        return "none"
    return "clear_shortest" if clear == shortest else "clear_longer"


@lru_cache(maxsize=64)
def hole_route(world: WorldConfig) -> HoleRoute:
    """`route_of` the world's map (cached per world: a breadth-first search, twice)."""
    return route_of(world.world_map)


def advice_for_route(route: HoleRoute, slippery: bool) -> str:
    """The hole advice a map whose routes are `route` allows, on slippery ice or not."""
    if route == "none":
        if slippery:
            return (
                "Every way to the goal passes next to a hole, so step past the holes with care "
                "and never into one, and choose the way that passes the fewest of them: a "
                "slip next to a hole can end the game."
            )
        return "Every way to the goal passes next to a hole: step past the holes, never into one."
    if route == "clear_longer":
        if slippery:
            return (
                "Stay well clear of the holes: choose paths that do not pass right next to a "
                "hole, even if they are longer, because a slip next to a hole can end the game."
            )
        return (
            "The shortest ways to the goal pass next to a hole: step past the holes, never "
            "into one (the ice does not slip, so passing next to one is safe)."
        )
    if slippery:
        return (
            "Stay clear of the holes: this map has ways to the goal that do not pass right "
            "next to a hole and are no longer than the others; take one, because a slip next "
            "to a hole can end the game."
        )
    return (
        "Stay clear of the holes: never step into one, and where two ways are as short, take "
        "the one that keeps a cell between you and the holes."
    )


def hole_advice(world: WorldConfig) -> str:
    """How to play near the holes on this map, in words a person can follow on it."""
    return advice_for_route(hole_route(world), world.slip > 0)
