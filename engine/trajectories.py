"""Demonstrations as trajectories in the layout of imitation's `TrajectoryWithRew`.

Researchers compare this project's learner with the `imitation` library's (BC, GAIL, AIRL,
MCE IRL), which takes `imitation.data.types.TrajectoryWithRew(obs, acts, infos, terminal,
rews)`. `imitation` itself pins an older Gymnasium, so it is not a dependency: `Trajectory`
has the same fields, shapes and checks, and `TrajectoryWithRew(**trajectory.as_dict())`
builds imitation's own type where it is installed.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from engine.demonstrations import Demonstration


@dataclass(frozen=True, eq=False)
class Trajectory:
    """One demonstration as imitation's `TrajectoryWithRew` lays it out (arrays read-only).

    T is the number of steps. `obs[t]` is the observation the environment gives,
    `[agent_cell, monster_cell]`, before step t, and `obs[T]` the one after the last step.
    `acts[t]` is the key pressed (`intended_action`; the ice may have slipped: see
    `infos[t]["executed_action"]`). `terminal` is False for a timeout (a truncation, not an
    end of the task). `rews[t]` is the ground-truth reward of step t.
    """

    obs: np.ndarray
    """Observations, int64 (T + 1, 2)."""
    acts: np.ndarray
    """Actions 0-3 (left, down, right, up), int64 (T,)."""
    infos: np.ndarray
    """One dict per step, object (T,): `executed_action`, and `outcome` on the last step."""
    terminal: bool
    """Whether the episode ended in the task (goal, hole, eaten) rather than by time."""
    rews: np.ndarray
    """Rewards, float32 (T,)."""

    def __post_init__(self) -> None:
        """imitation's own checks, so a trajectory built here is one it accepts."""
        if len(self.acts) == 0:
            raise ValueError("Degenerate trajectory: must have at least one action.")
        if len(self.obs) != len(self.acts) + 1:
            raise ValueError(
                f"expected one more observation than actions: {len(self.obs)} != "
                f"{len(self.acts)} + 1"
            )
        if self.infos is not None and len(self.infos) != len(self.acts):
            raise ValueError(
                f"infos when present must be present for each action: {len(self.infos)} != "
                f"{len(self.acts)}"
            )
        if self.rews.shape != (len(self.acts),):
            raise ValueError(
                f"rewards must be 1D array, one entry for each action: "
                f"{self.rews.shape} != ({len(self.acts)},)"
            )
        if not np.issubdtype(self.rews.dtype, np.floating):
            raise ValueError(f"rewards dtype {self.rews.dtype} not a float")
        for array in (self.obs, self.acts, self.infos, self.rews):
            array.setflags(write=False)

    def __len__(self) -> int:
        """Number of steps T (imitation's `len(trajectory)`)."""
        return len(self.acts)

    def as_dict(self) -> dict[str, Any]:
        """The fields by name: `imitation.data.types.TrajectoryWithRew(**trajectory.as_dict())`."""
        return {
            "obs": self.obs,
            "acts": self.acts,
            "infos": self.infos,
            "terminal": self.terminal,
            "rews": self.rews,
        }


def to_trajectory(demonstration: Demonstration) -> Trajectory:
    """`demonstration` as a `Trajectory` (ValueError for one without steps)."""
    steps = demonstration.steps
    obs = np.array(
        [(step.agent, step.monster) for step in steps]
        + [(demonstration.final_agent, demonstration.final_monster)],
        dtype=np.int64,
    )
    infos = np.empty(len(steps), dtype=object)
    for t, step in enumerate(steps):
        infos[t] = {"executed_action": step.executed_action, "outcome": None}
    if len(steps):
        infos[-1] = {**infos[-1], "outcome": demonstration.outcome}
    return Trajectory(
        obs=obs,
        acts=np.array([step.intended_action for step in steps], dtype=np.int64),
        infos=infos,
        terminal=demonstration.outcome != "timeout",
        rews=np.array([step.reward for step in steps], dtype=np.float32),
    )


def to_trajectories(demonstrations: Iterable[Demonstration]) -> list[Trajectory]:
    """Each demonstration as a `Trajectory`, in order (e.g. a session's `demonstrations`)."""
    return [to_trajectory(demonstration) for demonstration in demonstrations]
