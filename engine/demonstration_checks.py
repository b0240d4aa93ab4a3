"""Checks that demonstrations fit a world, before anything learns from them.

A demonstration from another map, or with a step the world's rules could not produce,
would silently teach the learner nonsense; the errors name the demonstration and the step.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable
from functools import cache

from engine.demonstrations import Demonstration
from engine.errors import DemonstrationError
from engine.world.config import WorldConfig
from engine.world.dynamics import move_table, step_reward
from engine.world.maps import WorldMap


def validate_demonstration(config: WorldConfig, demo: Demonstration) -> None:
    """Raise `DemonstrationError` unless every step of `demo` is possible in `config`'s world."""
    world_map = config.world_map
    track = set(world_map.track)
    moves = _moves(world_map)
    neighbours = world_map.track_neighbours
    ncells, holes, goal = world_map.ncells, world_map.holes, world_map.goal
    where = f"demonstration {demo.id!r}"
    if not demo.steps:
        raise DemonstrationError(f"{where} has no steps")
    if len(demo.steps) > config.max_steps:
        raise DemonstrationError(
            f"{where} has {len(demo.steps)} steps; this world stops episodes at {config.max_steps}"
        )
    states = demo.states()
    first_agent, _first_monster = states[0]
    if first_agent != world_map.start:
        raise DemonstrationError(
            f"{where} starts at cell {first_agent}, not at this map's start {world_map.start} "
            f"(is it from another map than {config.map_name}?)"
        )
    for k, ((agent, monster), (next_agent, next_monster)) in enumerate(
        itertools.pairwise(states), start=1
    ):
        step = demo.steps[k - 1]
        at = f"{where}, step {k}"
        for name, cell in (("agent", agent), ("agent", next_agent)):
            if not 0 <= cell < ncells:
                raise DemonstrationError(
                    f"{at}: {name} cell {cell} is outside the {config.map_name} map"
                )
        for cell in (monster, next_monster):
            if cell not in track:
                raise DemonstrationError(f"{at}: monster cell {cell} is not on the monster track")
        if config.slip == 0.0 and step.executed_action != step.intended_action:
            raise DemonstrationError(
                f"{at}: the executed action differs from the intended one in a world without slip"
            )
        if moves[agent][step.executed_action] != next_agent:
            raise DemonstrationError(
                f"{at}: action {step.executed_action} from cell {agent} cannot reach cell "
                f"{next_agent}"
            )
        # outcome_before_monster_moves and monster_moves, inlined: files are checked on load
        outcome = (
            "hole"
            if next_agent in holes
            else "goal"
            if next_agent == goal
            else "eaten"
            if next_agent == monster
            else None
        )
        if outcome is None:
            if next_monster not in (neighbours[monster] or (monster,)):
                raise DemonstrationError(
                    f"{at}: the monster cannot move from cell {monster} to cell {next_monster}"
                )
            if next_monster == next_agent:
                outcome = "eaten"
        elif next_monster != monster:
            raise DemonstrationError(f"{at}: the monster moved although the episode had ended")
        last = k == len(demo.steps)
        if outcome is not None and not last:
            raise DemonstrationError(f"{at}: the episode ended ({outcome}) but more steps follow")
        if abs(step.reward - _REWARDS[outcome]) > 1e-9:
            raise DemonstrationError(
                f"{at}: reward {step.reward} does not match the world's {step_reward(outcome)}"
            )
        if last:
            expected = outcome or ("timeout" if len(demo.steps) == config.max_steps else None)
            if expected is None:
                raise DemonstrationError(f"{where} stops after {k} steps without ending")
            if demo.outcome != expected:
                raise DemonstrationError(
                    f"{where}: the outcome is {demo.outcome!r} but its last step gives {expected!r}"
                )
    total = sum(s.reward for s in demo.steps)
    if abs(total - demo.return_) > 1e-6:
        raise DemonstrationError(
            f"{where}: recorded return {demo.return_} but steps sum to {total}"
        )


_REWARDS = {outcome: step_reward(outcome) for outcome in (None, "hole", "goal", "eaten")}


@cache
def _moves(world_map: WorldMap) -> tuple[tuple[int, ...], ...]:
    """`move_table` as nested tuples: indexing them is several times faster than numpy's
    element access, and every step of every game of a file is checked on load."""
    return tuple(tuple(int(cell) for cell in row) for row in move_table(world_map))


def validate_demonstrations(config: WorldConfig, demos: Iterable[Demonstration]) -> None:
    """Validate every demonstration; raise on the first that does not fit, naming it."""
    demos = list(demos)
    if not demos:
        raise DemonstrationError("there are no demonstrations to learn from")
    seen: set[str] = set()
    for demo in demos:
        if demo.id in seen:
            raise DemonstrationError(f"demonstration id {demo.id!r} appears twice")
        seen.add(demo.id)
        validate_demonstration(config, demo)
