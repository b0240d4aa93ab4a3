"""`to_trajectories` (issue 14): demonstrations in the field layout of imitation's
`TrajectoryWithRew` (its documented shapes and dtypes; imitation itself needs an old
Gymnasium, so its checks are restated here)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import engine
from engine.demonstrations import Demonstration, Step
from engine.simulation import simulate_demonstrations
from engine.trajectories import Trajectory, to_trajectories, to_trajectory
from engine.world import WorldConfig

# imitation.data.types.TrajectoryWithRew: Trajectory(obs, acts, infos, terminal) + rews.
IMITATION_FIELDS = ("obs", "acts", "infos", "terminal", "rews")


def test_fields_shapes_and_dtypes_follow_imitation() -> None:
    cfg = WorldConfig(slip=0.2)
    demos = simulate_demonstrations(cfg, "naive", n=6, seed=3)
    trajectories = engine.to_trajectories(demos)
    assert len(trajectories) == len(demos)
    for demo, trajectory in zip(demos, trajectories, strict=True):
        assert tuple(f.name for f in dataclasses.fields(Trajectory)) == IMITATION_FIELDS
        assert tuple(trajectory.as_dict()) == IMITATION_FIELDS
        steps = demo.length
        assert len(trajectory) == steps
        assert trajectory.obs.shape == (steps + 1, 2)  # (T + 1,) + observation shape
        assert trajectory.acts.shape == (steps,)
        assert trajectory.infos.shape == (steps,) and trajectory.infos.dtype == object
        assert trajectory.rews.shape == (steps,) and trajectory.rews.dtype == np.float32
        assert isinstance(trajectory.terminal, bool)
        # The observations are the environment's: [agent_cell, monster_cell].
        assert [tuple(o) for o in trajectory.obs] == demo.states()
        assert list(trajectory.acts) == [s.intended_action for s in demo.steps]
        assert [i["executed_action"] for i in trajectory.infos] == [
            s.executed_action for s in demo.steps
        ]
        assert trajectory.infos[-1]["outcome"] == demo.outcome
        assert float(trajectory.rews.sum()) == pytest.approx(demo.return_)
        assert trajectory.terminal == (demo.outcome != "timeout")
        assert not trajectory.obs.flags.writeable


def test_a_timeout_is_a_truncation_not_a_terminal() -> None:
    steps = tuple(
        Step(agent=0, monster=2, intended_action=0, executed_action=0, reward=-1.0)
        for _ in range(3)
    )
    demo = Demonstration(
        id="d000",
        round=0,
        steps=steps,
        final_agent=0,
        final_monster=6,
        outcome="timeout",
        **{"return": -3.0},
    )
    trajectory = to_trajectory(demo)
    assert trajectory.terminal is False
    assert trajectory.infos[-1]["outcome"] == "timeout"
    assert to_trajectories([]) == []


def test_the_checks_of_imitation_hold() -> None:
    obs = np.zeros((3, 2), dtype=np.int64)
    infos = np.array([{}, {}], dtype=object)
    with pytest.raises(ValueError, match="Degenerate"):
        Trajectory(obs[:1], np.zeros(0, np.int64), infos[:0], True, np.zeros(0, np.float32))
    with pytest.raises(ValueError, match="one more observation"):
        Trajectory(obs, np.zeros(3, np.int64), infos, True, np.zeros(3, np.float32))
    with pytest.raises(ValueError, match="not a float"):
        Trajectory(obs, np.zeros(2, np.int64), infos, True, np.zeros(2, np.int64))
