"""The Gymnasium environment: API conformance, rewards, outcomes and truncation (DESIGN §3)."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import engine  # noqa: F401 - registers WumpusWorld-v0
from engine.world.config import WorldConfig
from engine.world.env import WumpusWorldEnv

DOWN, RIGHT = 1, 2
SHORTEST_PATH = (DOWN, DOWN, RIGHT, DOWN, RIGHT, RIGHT)


@pytest.mark.parametrize("slip", [0.0, 0.1, 0.2])
def test_check_env_passes(slip: float) -> None:
    env = gymnasium.make("WumpusWorld-v0", slip=slip, render_mode="ansi")
    check_env(env.unwrapped, skip_render_check=False)


def test_six_step_win_returns_44() -> None:
    # Monster fixed at (0,2): it walks (0,2)-(1,2)-(2,2)..., so it may still cross the path;
    # search seeds for an uneaten run and check its return exactly.
    for seed in range(50):
        env = WumpusWorldEnv(slip=0.0)
        env.reset(seed=seed)
        total, outcomes = 0.0, []
        for action in SHORTEST_PATH:
            _, reward, terminated, truncated, info = env.step(action)
            total += reward
            outcomes.append(info["outcome"])
            if terminated or truncated:
                break
        if outcomes[-1] == "goal":
            assert len(outcomes) == 6
            assert outcomes[:-1] == [None] * 5
            assert total == 44.0
            return
    pytest.fail("no seed reached the goal along the shortest path")


def test_rewards_of_each_outcome() -> None:
    env = WumpusWorldEnv(slip=0.0, monster_start=2)
    env.reset(seed=0)
    # From (0,0) right to (0,1), then right onto the monster's track cell.
    env.agent, env.monster = 1, 2
    _, reward, terminated, _, info = env.step(RIGHT)
    assert (reward, terminated, info["outcome"]) == (-11.0, True, "eaten")
    env.reset(seed=0)
    env.agent, env.monster = 1, 10
    _, reward, terminated, _, info = env.step(DOWN)  # (1,1) is a hole
    assert (reward, terminated, info["outcome"]) == (-6.0, True, "hole")
    assert env.monster == 10, "a step that ends before the monster's move leaves it in place"
    env.reset(seed=0)
    env.agent, env.monster = 14, 8
    _, reward, terminated, _, info = env.step(RIGHT)
    assert (reward, terminated, info["outcome"]) == (49.0, True, "goal")


def test_truncation_reports_timeout() -> None:
    env = WumpusWorldEnv(slip=0.0, max_steps=7, monster_start=8)
    env.reset(seed=3)
    for step in range(7):
        # Walking left into the wall at (0,0) keeps the agent safe at the start.
        _, reward, terminated, truncated, info = env.step(0)
        assert reward == -1.0
        assert not terminated
        assert truncated == (step == 6)
        assert info["outcome"] == ("timeout" if step == 6 else None)


def test_monster_never_leaves_its_track() -> None:
    env = WumpusWorldEnv(slip=0.2)
    rng = np.random.default_rng(0)
    track = set(env.world_map.track)
    for episode in range(200):
        obs, _ = env.reset(seed=episode)
        assert obs[1] in track
        done = False
        while not done:
            before = int(obs[1])
            obs, _, terminated, truncated, _ = env.step(int(rng.integers(4)))
            assert obs[1] in track
            assert env.world_map.manhattan(before, int(obs[1])) in (0, 1)
            done = terminated or truncated


def test_stepping_after_the_end_is_refused() -> None:
    env = WumpusWorldEnv(slip=0.0, monster_start=8)
    env.reset(seed=0)
    env.agent, env.monster = 14, 8
    *_, info = env.step(RIGHT)
    assert info["outcome"] == "goal"
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(0)
    env.reset(seed=1)
    env.step(0)  # a new episode steps again


def test_render_shows_letters() -> None:
    env = WumpusWorldEnv(render_mode="ansi", monster_start=2)
    env.reset(seed=0)
    text = env.render()
    assert text.splitlines() == ["A . M .", ". H + H", "+ + + H", "H . . G"]


def test_bad_arguments_raise_clear_errors() -> None:
    with pytest.raises(ValueError, match="unknown map name 'nope'"):
        WumpusWorldEnv(map_name="nope")
    with pytest.raises(ValueError, match=r"slip must be in \[0, 1\]"):
        WumpusWorldEnv(slip=1.5)
    with pytest.raises(ValueError, match="render_mode"):
        WumpusWorldEnv(render_mode="rgb")
    env = WumpusWorldEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action must be 0-3"):
        env.step(7)
    with pytest.raises(ValueError, match="either config"):
        WumpusWorldEnv(config=WorldConfig(), slip=0.1)
