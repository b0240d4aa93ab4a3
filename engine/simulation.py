"""Simulated demonstrators (DESIGN §13): they play the optimal plan of what they believe.

`naive` ignores the monster, `optimal` plans with the true world; the corrective
demonstrator of the loop passes its own `Belief`. Episodes are sampled with the same step
rules as the Gymnasium env, so a simulated demonstration is indistinguishable from a
person's in the session file.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Literal

import numpy as np

from engine.demonstrations import Demonstration, DemonstrationSource, Step
from engine.planning import NAIVE, OPTIMAL, Belief, optimal_policy
from engine.world.config import WorldConfig
from engine.world.dynamics import N_ACTIONS, sample_step

DemonstratorName = Literal["naive", "optimal"]
_NAMED: dict[str, Belief] = {"naive": NAIVE, "optimal": OPTIMAL}


def demonstration_id(index: int) -> str:
    """The id of the `index`-th demonstration of a session: 'd000', 'd001', ..."""
    return f"d{index:03d}"


KeyChoice = Callable[[int, int], int]
"""`choose(agent_cell, monster_cell) -> action`: the key a demonstrator presses in a state."""


def run_episode(
    config: WorldConfig,
    choose: KeyChoice,
    rng: np.random.Generator,
    *,
    demo_id: str = "d000",
    round_index: int = 0,
    source: DemonstrationSource = "human",
) -> Demonstration:
    """Play one episode, pressing `choose(agent, monster)` on every step, with the world's
    own step rules (`sample_step`); `choose` may draw from the same `rng`."""
    world_map = config.world_map
    agent = world_map.start
    if config.monster_start == "random":
        monster = int(world_map.track[int(rng.integers(len(world_map.track)))])
    else:
        monster = int(config.monster_start)
    steps: list[Step] = []
    outcome: str | None = None
    while outcome is None:
        intended = choose(agent, monster)
        executed, new_agent, new_monster, outcome, reward = sample_step(
            world_map, config.slip, agent, monster, intended, rng
        )
        steps.append(
            Step(
                agent=agent,
                monster=monster,
                intended_action=intended,
                executed_action=executed,
                reward=reward,
            )
        )
        agent, monster = new_agent, new_monster
        if outcome is None and len(steps) >= config.max_steps:
            outcome = "timeout"
    return Demonstration(
        id=demo_id,
        round=round_index,
        steps=tuple(steps),
        final_agent=agent,
        final_monster=monster,
        outcome=outcome,
        source=source,
        **{"return": float(sum(s.reward for s in steps))},
    )


def play_episode(
    config: WorldConfig,
    policy: np.ndarray,
    rng: np.random.Generator,
    *,
    random_action_rate: float = 0.0,
    demo_id: str = "d000",
    round_index: int = 0,
    source: DemonstrationSource = "human",
) -> Demonstration:
    """Play one episode of `policy[agent, monster]`, pressing a random key on a share of steps."""

    def choose(agent: int, monster: int) -> int:
        intended = int(policy[agent, monster])
        if random_action_rate and rng.random() < random_action_rate:
            intended = int(rng.integers(N_ACTIONS))
        return intended

    return run_episode(config, choose, rng, demo_id=demo_id, round_index=round_index, source=source)


def simulate_demonstrations(
    config: WorldConfig,
    demonstrator: DemonstratorName | Belief,
    n: int,
    seed: int,
    *,
    round: int = 0,
    first_index: int = 0,
) -> list[Demonstration]:
    """`n` demonstrations by a simulated demonstrator, deterministic for `seed`.

    `demonstrator` is "naive", "optimal" or a `Belief` (the corrective demonstrator).
    Ids run from `demonstration_id(first_index)`.
    """
    if isinstance(demonstrator, str):
        if demonstrator not in _NAMED:
            raise ValueError(
                f"unknown demonstrator {demonstrator!r}: use 'naive', 'optimal' or a Belief"
            )
        belief, source = _NAMED[demonstrator], demonstrator
    elif isinstance(demonstrator, Belief):
        belief, source = demonstrator, "corrective"
    else:
        raise ValueError(
            f"demonstrator must be 'naive', 'optimal' or a Belief, got {demonstrator!r}"
        )
    if isinstance(n, bool) or not isinstance(n, int) or n < 0:
        raise ValueError(f"n must be a whole number >= 0, got {n!r}")
    policy = optimal_policy(config, belief)
    rng = np.random.default_rng(seed)
    return [
        play_episode(
            config,
            policy,
            rng,
            random_action_rate=belief.random_action_rate,
            demo_id=demonstration_id(first_index + i),
            round_index=round,
            source=source,
        )
        for i in range(n)
    ]
