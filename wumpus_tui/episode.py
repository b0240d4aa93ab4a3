"""A demonstration in progress: the joint state, the steps so far, the world's randomness.

Game state lives here, not in widgets (Textual's "attributes down"): the demonstration screen
owns one `LiveEpisode`, feeds it key presses, and hands the grid widget a `GridState` to draw.
Textual-free, so it is tested and benchmarked without a terminal.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from engine.demonstrations import Demonstration, Step
from engine.world import WorldConfig, WorldMap
from engine.world.dynamics import sample_step

OUTCOME_WORDS = {
    "goal": "reached the goal",
    "hole": "fell into a hole",
    "eaten": "was eaten by the monster",
    "timeout": "ran out of moves",
}
"""How an outcome of the agent is said to the user."""

YOUR_OUTCOME_WORDS = {**OUTCOME_WORDS, "eaten": "were caught by the monster"}
"""How the outcome of the user's own game is said ("you ...")."""


@dataclass(frozen=True)
class GridState:
    """What the grid widget draws: the map and where the agent and the monster stand."""

    world_map: WorldMap
    agent: int
    monster: int
    outcome: str | None = None


def episode_seed(base_seed: int, session_seed: int, index: int, attempt: int) -> list[int]:
    """The seed of one episode, so a given session and key sequence always plays the same."""
    return [base_seed, session_seed, index, attempt]


@dataclass
class LiveEpisode:
    """One episode being played by key presses; `move` returns the Demonstration when it ends."""

    config: WorldConfig
    rng: np.random.Generator
    agent: int = -1
    monster: int = -1
    steps: list[Step] = field(default_factory=list)
    outcome: str | None = None

    @classmethod
    def start(cls, config: WorldConfig, seed: list[int] | int) -> LiveEpisode:
        """A fresh episode: the agent on S, the monster placed as the world says."""
        rng = np.random.default_rng(seed)
        world_map = config.world_map
        if config.monster_start == "random":
            monster = int(world_map.track[int(rng.integers(len(world_map.track)))])
        else:
            monster = int(config.monster_start)
        return cls(config=config, rng=rng, agent=world_map.start, monster=monster)

    @property
    def state(self) -> GridState:
        """The grid to draw now."""
        return GridState(self.config.world_map, self.agent, self.monster, self.outcome)

    def move(self, action: int) -> bool:
        """Take one step with the intended `action`; True when the episode has just ended."""
        if self.outcome is not None:
            return False
        executed, agent, monster, outcome, reward = sample_step(
            self.config.world_map, self.config.slip, self.agent, self.monster, action, self.rng
        )
        self.steps.append(
            Step(
                agent=self.agent,
                monster=self.monster,
                intended_action=action,
                executed_action=executed,
                reward=reward,
            )
        )
        self.agent, self.monster = agent, monster
        if outcome is None and len(self.steps) >= self.config.max_steps:
            outcome = "timeout"
        self.outcome = outcome
        return outcome is not None

    @property
    def slipped(self) -> bool:
        """True if the ice turned the last step into another direction."""
        return bool(self.steps) and self.steps[-1].executed_action != self.steps[-1].intended_action

    def to_demonstration(
        self, demo_id: str, round_index: int, clock: Callable[[], str]
    ) -> Demonstration:
        """The finished episode as a session record (ValueError while it is still going)."""
        if self.outcome is None:
            raise ValueError("the episode has not ended yet")
        return Demonstration(
            id=demo_id,
            round=round_index,
            steps=tuple(self.steps),
            final_agent=self.agent,
            final_monster=self.monster,
            outcome=self.outcome,
            source="human",
            created_at=clock(),
            **{"return": float(sum(step.reward for step in self.steps))},
        )


def replay_frames(demonstration: Demonstration, world_map: WorldMap) -> list[GridState]:
    """Every state of an episode, s_0 ... s_T, as grids for the replay to animate."""
    frames = [GridState(world_map, a, m) for a, m in demonstration.states()]
    last = frames[-1]
    frames[-1] = GridState(world_map, last.agent, last.monster, demonstration.outcome)
    return frames
