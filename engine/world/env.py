"""`WumpusWorldEnv`: the Gymnasium environment of DESIGN §3."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from engine.world.config import WorldConfig
from engine.world.dynamics import N_ACTIONS, sample_step
from engine.world.render import HumanWindow, rgb_frame

if TYPE_CHECKING:
    from engine.world.maps import WorldMap


class WumpusWorldEnv(gym.Env):
    """
    Wumpus World: walk a grid from the start to the goal without falling into a hole or
    meeting the monster that walks its track.

    ## Description
    The 4x4 map has FrozenLake's layout (`S` start, `F` a free cell, `H` hole, `G` goal). A
    monster lives on a track of five cells ((0,2) (1,2) (2,2) (2,1) (2,0)); every step it
    moves to a uniformly random neighbouring track cell, so it turns back at random. With
    probability `slip` a move goes a uniformly random way (the game calls it slippery ice).

    ## Action Space
    `Discrete(4)`: 0 left, 1 down, 2 right, 3 up (FrozenLake's order).

    ## Observation Space
    `MultiDiscrete([ncells, ncells])`: `[agent_cell, monster_cell]`, cells `row * ncol + col`.

    ## Starting State
    The agent on `S`; the monster uniformly on its track (`monster_start="random"`), or on
    the given track cell.

    ## Rewards
    -1 every step; -5 more for a hole, +50 more for the goal, -10 more for being eaten. A
    six-step win returns 44.

    ## Episode End
    One step: the agent moves (with probability `slip` in a uniformly random direction; off
    the grid it stays); a hole, then the goal, then the monster's cell end the episode;
    otherwise the monster moves and ends it if it lands on the agent. Truncated after
    `max_steps` steps (100). `gymnasium.make` also wraps it in `TimeLimit(max_episode_steps=100)`
    and `TimeoutOutcome`, so a shorter `max_episode_steps=N` ends with outcome "timeout" too.

    ## Rendering
    `"ansi"`: the grid as text (A agent, M monster, H hole, G goal). `"rgb_array"`: a uint8
    image, 32 pixels a cell (for video recorders and `gymnasium.utils.play`, whose keys
    `get_keys_to_action()` gives: w a s d). `"human"`: a pygame window where a display and
    pygame exist; otherwise one warning and the text grid on stdout.

    The world has no "stay" action, so `play`'s no-op (action 0, left) would walk left on
    every frame without a key: play it turn by turn, as the app does, with
    `play(env, wait_on_player=True)` (a step only while a key is held).

    ## Information
    `info["outcome"]` is "goal", "hole", "eaten" or "timeout" on the last step, None before;
    `info["intended_action"]`, `info["executed_action"]` tell whether the ice slipped.

    ## Arguments
    `gymnasium.make("WumpusWorld-v0", slip=0.1, map_name="4x4", monster_start="random",
    max_steps=100, map_seed=0, render_mode="ansi")`, or `config=WorldConfig(...)` (or the same
    settings as a mapping, which is what `EnvSpec.from_json` gives back).

    ## Version History
    * v0: initial version; registered with `max_episode_steps=100`, rgb_array and human
      rendering added without changing the dynamics.
    """

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["ansi", "rgb_array", "human"],
        "render_fps": 4,
    }

    def __init__(
        self,
        render_mode: str | None = None,
        *,
        config: WorldConfig | Mapping[str, Any] | None = None,
        **settings: Any,
    ) -> None:
        if config is not None and settings:
            raise ValueError("pass either config=WorldConfig(...) or keyword settings, not both")
        if isinstance(config, Mapping):  # a spec read back from JSON holds the config as a dict
            config = WorldConfig(**config)
        self.config = config if config is not None else WorldConfig(**settings)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            modes = ", ".join(repr(mode) for mode in self.metadata["render_modes"])
            raise ValueError(f"render_mode must be None or one of {modes}, got {render_mode!r}")
        self.render_mode = render_mode
        self._window: HumanWindow | None = None
        self.world_map = self.config.world_map
        n = self.world_map.ncells
        self.observation_space = spaces.MultiDiscrete([n, n])
        self.action_space = spaces.Discrete(N_ACTIONS)
        self.agent = self.world_map.start
        self.monster = self.world_map.track[0]
        self.steps = 0
        self.last_outcome: str | None = None

    def _observation(self) -> np.ndarray:
        return np.array([self.agent, self.monster], dtype=np.int64)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode; all randomness comes from `self.np_random`."""
        super().reset(seed=seed)
        self.agent = self.world_map.start
        start = self.config.monster_start
        if start == "random":
            track = self.world_map.track
            self.monster = int(track[int(self.np_random.integers(len(track)))])
        else:
            self.monster = int(start)
        self.steps = 0
        self.last_outcome = None
        if self.render_mode == "human":
            self.render()
        return self._observation(), {"outcome": None}

    def step(self, action: int) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Take one step; see the class docstring for the order of events."""
        if not self.action_space.contains(action):
            raise ValueError(f"action must be 0-3 (left, down, right, up), got {action!r}")
        if self.last_outcome is not None:
            # The tabular model sends terminal states to the absorbing state; walking off the
            # goal (or out of a hole) would be a world the model does not describe.
            raise RuntimeError(
                f"the episode has ended ({self.last_outcome}): call reset() before step()"
            )
        executed, self.agent, self.monster, outcome, reward = sample_step(
            self.world_map, self.config.slip, self.agent, self.monster, int(action), self.np_random
        )
        self.steps += 1
        terminated = outcome is not None
        truncated = not terminated and self.steps >= self.config.max_steps
        if truncated:
            outcome = "timeout"
        self.last_outcome = outcome
        info = {"outcome": outcome, "intended_action": int(action), "executed_action": executed}
        if self.render_mode == "human":
            self.render()
        return self._observation(), reward, terminated, truncated, info

    def render(self) -> str | np.ndarray | None:
        """The current picture in `render_mode`: text ("ansi"), an RGB image ("rgb_array"),
        or a window ("human", returns None); None without a render mode."""
        if self.render_mode == "ansi":
            return render_grid(self.world_map, self.agent, self.monster) + "\n"
        if self.render_mode == "rgb_array":
            return rgb_frame(self.world_map, self.agent, self.monster)
        if self.render_mode == "human":
            if self._window is None:
                self._window = HumanWindow(self.metadata["render_fps"])
            self._window.show(
                rgb_frame(self.world_map, self.agent, self.monster),
                render_grid(self.world_map, self.agent, self.monster) + "\n",
            )
        return None

    def close(self) -> None:
        """Close the human-mode window, if one was opened."""
        if self._window is not None:
            self._window.close()
            self._window = None
        super().close()

    def get_keys_to_action(self) -> dict[tuple[str, ...], int]:
        """Keys for `gymnasium.utils.play`: a left, s down, d right, w up.

        Pass `wait_on_player=True` to `play`: every action moves, so there is no no-op to
        give it, and its default (0) would walk left on every frame without a key.
        """
        return {("a",): 0, ("s",): 1, ("d",): 2, ("w",): 3}


def render_grid(world_map: WorldMap, agent: int, monster: int) -> str:
    """The grid as lines of letters: A agent, M monster (X both), H, G, S, '.' ice, '+' track."""
    track = set(world_map.track)
    lines = []
    for row in range(world_map.nrow):
        chars = []
        for col in range(world_map.ncol):
            cell = world_map.cell(row, col)
            if cell == agent and cell == monster:
                ch = "X"
            elif cell == agent:
                ch = "A"
            elif cell == monster:
                ch = "M"
            else:
                letter = world_map.letter(cell)
                ch = "." if letter == "F" else letter
                if ch == "." and cell in track:
                    ch = "+"
            chars.append(ch)
        lines.append(" ".join(chars))
    return "\n".join(lines)
