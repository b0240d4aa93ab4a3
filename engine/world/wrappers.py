"""`TimeoutOutcome`: an outside time limit still says how the episode ended.

`gymnasium.make("WumpusWorld-v0")` wraps the environment in `TimeLimit(max_episode_steps=100)`
(so `TimeAwareObservation` and other clients know the limit); a limit shorter than the world's
own `max_steps` truncates an episode that the environment itself never saw end. This wrapper,
which the registration puts outside the `TimeLimit`, fills in `info["outcome"] = "timeout"`
on such a step, so the outcome means the same whoever cut the episode short.
"""

from __future__ import annotations

from typing import Any, SupportsFloat

import gymnasium as gym
from gymnasium.utils import RecordConstructorArgs


class TimeoutOutcome(gym.Wrapper, RecordConstructorArgs):
    """Report `info["outcome"] == "timeout"` on a truncated step that has no outcome yet.

    Wrap any `TimeLimit` of your own in it too: `TimeoutOutcome(TimeLimit(env, 20))`.
    """

    def __init__(self, env: gym.Env) -> None:
        RecordConstructorArgs.__init__(self)
        gym.Wrapper.__init__(self, env)

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        """Step the wrapped environment; name the outcome of an outside truncation."""
        observation, reward, terminated, truncated, info = self.env.step(action)
        if truncated and not terminated and info.get("outcome") is None:
            info = {**info, "outcome": "timeout"}
        return observation, reward, terminated, truncated, info
