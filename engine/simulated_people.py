"""Simulated people (DESIGN §13, last paragraph): play that hesitates, misclicks and stalls.

The simulated demonstrators of `engine.simulation` play a plan perfectly; people do not. A
person waits while the monster passes (walks into the edge of the map), presses a wrong key
now and then, plays some games carelessly (straight for the goal, ignoring the monster), and
may leave a game standing until its 100 steps run out. The learner must hold on such play:
these games are what the tests and `benchmarks` check it against.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.demonstrations import Demonstration
from engine.planning import NAIVE, OPTIMAL, optimal_policy
from engine.simulation import demonstration_id, run_episode
from engine.world.config import WorldConfig
from engine.world.dynamics import DOWN, LEFT, N_ACTIONS, RIGHT, UP


@dataclass(frozen=True)
class Person:
    """How a simulated person plays.

    Args:
        wrong_key_rate: share of steps on which another key than the meant one is pressed.
        careless_share: share of games played straight for the goal, ignoring the monster.
        hesitation: chance, on each step at an edge with the monster 2 steps away, of
            waiting a turn (walking into the edge) on top of what the plan does.
        stalled_games: how many of the games (the first ones) are left standing at the
            start until the step limit runs out.
    """

    wrong_key_rate: float = 0.12
    careless_share: float = 0.3
    hesitation: float = 0.5
    stalled_games: int = 0

    def __post_init__(self) -> None:
        for name in ("wrong_key_rate", "careless_share", "hesitation"):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"{name} must be between 0 and 1, got {value!r}")
        if self.stalled_games < 0:
            raise ValueError(f"stalled_games must be >= 0, got {self.stalled_games!r}")


CAREFUL_PERSON = Person(wrong_key_rate=0.1, careless_share=0.0, hesitation=0.3)
"""A person giving corrective games: careful, yet still hesitating and misclicking."""


def _edge_wait(config: WorldConfig, agent: int) -> int | None:
    """A key that walks into the edge from `agent` (a wait), or None in the middle."""
    world_map = config.world_map
    row, col = world_map.row_col(agent)
    for action, at_edge in (
        (LEFT, col == 0),
        (UP, row == 0),
        (RIGHT, col == world_map.ncol - 1),
        (DOWN, row == world_map.nrow - 1),
    ):
        if at_edge:
            return action
    return None


def play_like_a_person(
    config: WorldConfig,
    person: Person,
    rng: np.random.Generator,
    *,
    stalled: bool,
    policy: np.ndarray,
    demo_id: str,
    round_index: int,
) -> Demonstration:
    """One game by `person` playing `policy[agent, monster]` (the careful or the careless
    plan), with its waits and wrong keys; stalled: waits at the edge, no key astray."""

    def choose(agent: int, monster: int) -> int:
        meant = int(policy[agent, monster])
        wait = _edge_wait(config, agent)
        if stalled and wait is not None:
            meant = wait
        elif (
            wait is not None
            and config.world_map.manhattan(agent, monster) == 2
            and rng.random() < person.hesitation
        ):
            meant = wait  # let it pass (next to it, a wait could be caught)
        if not stalled and rng.random() < person.wrong_key_rate:
            return int((meant + 1 + rng.integers(N_ACTIONS - 1)) % N_ACTIONS)
        return meant

    return run_episode(
        config, choose, rng, demo_id=demo_id, round_index=round_index, source="human"
    )


def simulate_people(
    config: WorldConfig,
    n: int,
    seed: int,
    *,
    person: Person | None = None,
    round: int = 0,
    first_index: int = 0,
) -> list[Demonstration]:
    """`n` games by a simulated person, deterministic for `seed` (ids from `first_index`).

    The first `person.stalled_games` games stall; of the rest, a `careless_share` (rounded,
    at random positions) ignore the monster.
    """
    person = person or Person()
    if isinstance(n, bool) or not isinstance(n, int) or n < 0:
        raise ValueError(f"n must be a whole number >= 0, got {n!r}")
    rng = np.random.default_rng(seed)
    playing = max(n - person.stalled_games, 0)
    careless = set(
        int(i)
        for i in rng.choice(
            playing, size=round_half(person.careless_share * playing), replace=False
        )
    )
    plans = {False: optimal_policy(config, OPTIMAL), True: optimal_policy(config, NAIVE)}
    games = []
    for i in range(n):
        stalled = i < person.stalled_games
        games.append(
            play_like_a_person(
                config,
                person,
                rng,
                stalled=stalled,
                policy=plans[not stalled and (i - person.stalled_games) in careless],
                demo_id=demonstration_id(first_index + i),
                round_index=round,
            )
        )
    return games


def round_half(x: float) -> int:
    """`x` rounded half up (Python's round() rounds half to even)."""
    return int(np.floor(x + 0.5))
