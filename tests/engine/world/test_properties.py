"""World invariants on random maps, slips and seeds (hypothesis)."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from engine.features import feature_matrix
from engine.model import TabularModel
from engine.world.config import WorldConfig
from engine.world.env import WumpusWorldEnv

configs = st.builds(
    WorldConfig,
    map_name=st.sampled_from(["4x4", "5x5", "6x6", "7x7", "8x8"]),
    slip=st.floats(0.0, 1.0),
    map_seed=st.integers(0, 1000),
)


@given(configs)
def test_model_is_a_proper_distribution(config: WorldConfig) -> None:
    model = TabularModel.from_config(config)
    sums = np.asarray(model.transitions.sum(axis=1)).ravel()
    np.testing.assert_allclose(sums, 1.0, atol=1e-9)
    assert np.all(model.transitions.data > 0)
    # Terminal states and the absorbing state lead only to the absorbing state.
    done = np.append(np.flatnonzero(model.terminal), model.absorbing)
    rows = (done[:, None] * 4 + np.arange(4)).ravel()
    block = model.transitions[rows]
    assert np.all(block.indices == model.absorbing)
    features = feature_matrix(model)
    assert features.shape == (model.n_states - 1, 5)
    assert features.min() >= 0.0 and features.max() <= 1.0


@given(configs, st.integers(0, 2**31 - 1))
def test_env_steps_are_possible_under_the_model(config: WorldConfig, seed: int) -> None:
    model = TabularModel.from_config(config)
    env = WumpusWorldEnv(config=config)
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    track = set(config.world_map.track)
    for _ in range(30):
        s = model.state_index(int(obs[0]), int(obs[1]))
        action = int(rng.integers(4))
        obs, reward, terminated, truncated, _ = env.step(action)
        nxt = model.state_index(int(obs[0]), int(obs[1]))
        # The sparse rows (row s*A + a), on every map: the dense P of 8x8 is large, but the
        # check must not be skipped there (issue 13).
        assert model.transitions[s * 4 + action, nxt] > 0
        assert obs[1] in track
        assert reward == model.entry_reward[nxt]
        assert terminated == bool(model.terminal[nxt])
        if terminated or truncated:
            obs, _ = env.reset(seed=seed + 1)
