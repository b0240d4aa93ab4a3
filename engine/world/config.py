"""`WorldConfig`: the settings of one world (map, slip, monster start, episode limit)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from engine.world.maps import WorldMap, get_world_map


@dataclass(frozen=True)
class WorldConfig:
    """The settings of a Wumpus World, validated on construction.

    Frozen and hashable: tabular models and plans are cached per configuration.

    Args:
        map_name: "4x4" (default), "8x8", or a generated "NxN".
        slip: probability that the executed action is drawn uniformly from all four
            actions instead of the intended one; 0 is deterministic, the paper uses 0.1, 0.2.
        monster_start: "random" (uniform over the track) or a track cell index.
        max_steps: episodes are truncated after this many steps (outcome "timeout").
        map_seed: seed of a generated map (ignored for 4x4 and 8x8).
    """

    map_name: str = "4x4"
    slip: float = 0.0
    monster_start: Literal["random"] | int = "random"
    max_steps: int = 100
    map_seed: int = 0

    def __post_init__(self) -> None:
        if isinstance(self.slip, bool) or not isinstance(self.slip, int | float):
            raise ValueError(f"slip must be a number in [0, 1], got {self.slip!r}")
        if not 0.0 <= float(self.slip) <= 1.0:
            raise ValueError(f"slip must be in [0, 1], got {self.slip!r}")
        object.__setattr__(self, "slip", float(self.slip))
        if isinstance(self.max_steps, bool) or not isinstance(self.max_steps, int):
            raise ValueError(f"max_steps must be a whole number, got {self.max_steps!r}")
        if self.max_steps < 1:
            raise ValueError(f"max_steps must be at least 1, got {self.max_steps}")
        seed = self.map_seed
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            # Checked here, not by numpy ("expected non-negative integer", "SeedSequence
            # expects int"), so `gymnasium.make(map_seed=-1)` is refused in plain words.
            raise ValueError(f"map_seed must be a whole number 0 or more, got {seed!r}")
        world_map = get_world_map(self.map_name, self.map_seed)  # raises on unknown names
        if self.monster_start != "random":
            start = self.monster_start
            if isinstance(start, bool) or not isinstance(start, int):
                raise ValueError(f"monster_start must be 'random' or a track cell, got {start!r}")
            if start not in world_map.track:
                raise ValueError(
                    f"monster_start {start} is not on the monster track {world_map.track}"
                )

    @property
    def world_map(self) -> WorldMap:
        """The map these settings name."""
        return get_world_map(self.map_name, self.map_seed)
