"""Wumpus TUI's domain: the world, reward learning, attribution, explanation and sessions.

Usable from a notebook without the TUI. Importing `engine` registers the Gymnasium id
`WumpusWorld-v0`; the heavy parts (torch, shap, LLM SDKs) load only when first used.
"""

from __future__ import annotations

import importlib
from typing import Any

import gymnasium

__version__ = "0.1.0"

if "WumpusWorld-v0" not in gymnasium.registry:
    # The limit is the world's own (max_steps=100), told to gymnasium so that TimeLimit and
    # TimeAwareObservation know it; TimeoutOutcome names the outcome of a shorter limit.
    gymnasium.register(
        id="WumpusWorld-v0",
        entry_point="engine.world.env:WumpusWorldEnv",
        max_episode_steps=100,
        additional_wrappers=(
            gymnasium.envs.registration.WrapperSpec(
                name="TimeoutOutcome",
                entry_point="engine.world.wrappers:TimeoutOutcome",
                kwargs={},
            ),
        ),
    )

_EXPORTS = {
    "WorldConfig": "engine.world.config",
    "WorldMap": "engine.world.maps",
    "get_world_map": "engine.world.maps",
    "WumpusWorldEnv": "engine.world.env",
    "TabularModel": "engine.model",
    "FEATURE_NAMES": "engine.features",
    "FEATURE_DESCRIPTIONS": "engine.features",
    "FEATURE_INTENT": "engine.features",
    "feature_matrix": "engine.features",
    "Belief": "engine.planning",
    "optimal_policy": "engine.planning",
    "exact_evaluation": "engine.planning",
    "evaluate_policy": "engine.evaluation",
    "EvaluationResult": "engine.evaluation_result",
    "Step": "engine.demonstrations",
    "Demonstration": "engine.demonstrations",
    "simulate_demonstrations": "engine.simulation",
    "learn_reward": "engine.irl",
    "IRLSettings": "engine.irl",
    "LearnedReward": "engine.irl",
    "attribute_reward": "engine.attribution",
    "visited_states": "engine.attribution",
    "Trajectory": "engine.trajectories",
    "to_trajectories": "engine.trajectories",
    "Session": "engine.session",
}

__all__ = [*sorted(_EXPORTS), "__version__"]


def __getattr__(name: str) -> Any:
    """Import public names on first use, so `import engine` stays light."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'engine' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
