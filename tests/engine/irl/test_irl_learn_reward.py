"""`learn_reward`'s contract: results, bad input, determinism, progress and cancellation."""

from __future__ import annotations

import json
import pickle
import subprocess
import sys

import numpy as np
import pytest

from engine.errors import Cancelled, DemonstrationError
from engine.features import feature_matrix
from engine.irl import IRLSettings, LearnedReward, RewardNetwork, learn_reward
from engine.model import TabularModel
from engine.simulation import simulate_demonstrations
from engine.world.config import WorldConfig

QUICK = IRLSettings(max_iterations=30, min_iterations=0)


@pytest.fixture(scope="module")
def config() -> WorldConfig:
    return WorldConfig()


@pytest.fixture(scope="module")
def demos(config: WorldConfig) -> list:
    return simulate_demonstrations(config, "optimal", 15, 0)


@pytest.fixture(scope="module")
def learned(config: WorldConfig, demos: list) -> LearnedReward:
    return learn_reward(config, demos, seed=0, settings=QUICK)


def test_importing_irl_does_not_import_torch() -> None:
    code = "import sys, engine.irl; print('torch' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_result_shapes_and_fields(config: WorldConfig, learned: LearnedReward) -> None:
    model = TabularModel.from_config(config)
    ncells = config.world_map.ncells
    assert learned.policy.shape == (ncells, ncells)
    assert learned.policy.dtype == np.int64
    assert set(np.unique(learned.policy)) <= {0, 1, 2, 3}
    assert learned.state_reward.shape == (model.n_states - 1,)
    assert learned.state_reward.dtype == np.float64
    assert learned.iterations == len(learned.loss_curve) == 30
    assert all(np.isfinite(learned.loss_curve))
    assert learned.settings == QUICK
    assert learned.horizon == max(
        d.length for d in simulate_demonstrations(config, "optimal", 15, 0)
    )
    assert learned.seconds > 0
    assert np.all(np.abs(learned.state_reward) < QUICK.reward_bound)


def test_reward_function_evaluates_the_trained_network(
    config: WorldConfig, learned: LearnedReward
) -> None:
    features = feature_matrix(TabularModel.from_config(config))
    np.testing.assert_allclose(learned.reward_function(features), learned.state_reward, atol=1e-12)
    clone = pickle.loads(pickle.dumps(learned))
    np.testing.assert_allclose(clone.reward_function(features[:7]), learned.state_reward[:7])
    stored = json.loads(json.dumps(learned.network_state))
    rebuilt = RewardNetwork.from_state_dict(stored, learned.settings.shape)
    np.testing.assert_allclose(rebuilt(features), learned.state_reward, atol=1e-12)
    with pytest.raises(ValueError, match=r"\(n, 5\)"):
        learned.reward_function(features[:, :4])


def test_loss_falls(learned: LearnedReward) -> None:
    assert learned.loss_curve[-1] < learned.loss_curve[0]


def test_same_seed_same_result(config: WorldConfig, demos: list, learned: LearnedReward) -> None:
    again = learn_reward(config, demos, seed=0, settings=QUICK)
    np.testing.assert_array_equal(again.policy, learned.policy)
    assert again.loss_curve == learned.loss_curve
    other = learn_reward(config, demos, seed=1, settings=QUICK)
    assert other.loss_curve != learned.loss_curve


def test_no_demonstrations_is_a_clear_error(config: WorldConfig) -> None:
    with pytest.raises(DemonstrationError, match="no demonstrations"):
        learn_reward(config, [], settings=QUICK)


def test_demonstration_from_another_map(config: WorldConfig, demos: list) -> None:
    foreign = simulate_demonstrations(WorldConfig(map_name="8x8"), "optimal", 1, 0, first_index=7)
    with pytest.raises(DemonstrationError, match=r"'d007'.*another map than 4x4"):
        learn_reward(config, [*demos[:3], *foreign], settings=QUICK)


def test_impossible_step_names_demonstration_and_step(config: WorldConfig, demos: list) -> None:
    bad = demos[2]
    steps = list(bad.steps)
    # Step 2 claims the agent moved right but it lands where "down" would take it.
    steps[1] = steps[1].model_copy(update={"executed_action": (steps[1].executed_action + 1) % 4})
    broken = bad.model_copy(update={"steps": tuple(steps)})
    with pytest.raises(DemonstrationError, match=rf"{broken.id!r}, step 2"):
        learn_reward(config, [demos[0], broken], settings=QUICK)


def test_cancellation_raises_cancelled(config: WorldConfig, demos: list) -> None:
    polls = []

    def should_stop() -> bool:
        polls.append(1)
        return len(polls) > 3

    with pytest.raises(Cancelled, match="iteration 4"):
        learn_reward(config, demos, settings=QUICK, should_stop=should_stop)


def test_progress_is_rate_limited_and_reports_the_last_iteration(
    config: WorldConfig, demos: list
) -> None:
    calls: list[tuple[int, float]] = []
    settings = IRLSettings(max_iterations=40, min_iterations=0, progress_interval=3600.0)
    learned = learn_reward(
        config, demos, settings=settings, progress=lambda i, x: calls.append((i, x))
    )
    assert calls[-1] == (learned.iterations, learned.loss_curve[-1])
    assert len(calls) <= 2
    every = []
    learn_reward(
        config,
        demos,
        settings=IRLSettings(max_iterations=5, min_iterations=0, progress_interval=0),
        progress=lambda i, x: every.append(i),
    )
    assert every == [1, 2, 3, 4, 5]


def test_stopping_rule_can_end_before_max_iterations(config: WorldConfig, demos: list) -> None:
    settings = IRLSettings(max_iterations=500, min_iterations=0, patience=5, tolerance=10.0)
    assert learn_reward(config, demos, settings=settings).iterations == 6


def test_torch_thread_count_is_restored(config: WorldConfig, demos: list) -> None:
    import torch

    before = torch.get_num_threads()
    learn_reward(config, demos, settings=QUICK)
    assert torch.get_num_threads() == before


@pytest.mark.parametrize(
    "kwargs",
    [{"hidden_size": 0}, {"learning_rate": 0.0}, {"reward_bound": -1.0}, {"patience": 0}],
)
def test_bad_settings_are_value_errors(kwargs: dict) -> None:
    with pytest.raises(ValueError, match=next(iter(kwargs))):
        IRLSettings(**kwargs)
