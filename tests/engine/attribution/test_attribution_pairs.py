"""The fast attribution path (`RewardNetwork.pair_rewards`) gives the generic path's values.

Both must equal shap's exact explainer to 1e-12, on the maps a round explains (4x4, 8x8)
and on a 16x16-sized case, with the people and the paper reward shapes; and the fallbacks
(codes past int64, deduplication by sorting) must give the same numbers.
"""

from __future__ import annotations

from itertools import pairwise

import numpy as np
import pytest

from engine.attribution import attribute_reward, composite, visited_states
from engine.attribution.shapley import direct_shapley_values, shap_exact_values
from engine.features import feature_matrix
from engine.irl.network import RewardNetwork
from engine.irl.reward_shape import RewardShape
from engine.irl.settings import IRLSettings
from engine.model import TabularModel
from engine.simulation import simulate_demonstrations
from engine.world import WorldConfig

SHAPES = {
    "people": IRLSettings().shape,
    "paper": IRLSettings.paper().shape,
}
"""time_never_pays true (people) and false (paper)."""


def random_network(shape: RewardShape, seed: int = 0, hidden: int = 64) -> RewardNetwork:
    """A seeded 5 -> hidden -> hidden -> 1 network whose raw outputs span a few units."""
    rng = np.random.default_rng(seed)
    sizes = [5, hidden, hidden, 1]
    layers = tuple(
        (rng.normal(0, 1.5 / np.sqrt(n_in), (n_out, n_in)), rng.normal(0, 0.3, n_out))
        for n_in, n_out in pairwise(sizes)
    )
    return RewardNetwork(layers=layers, shape=shape)


def round_case(map_name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(background, rows, weights) as a round builds them: 15 optimal games, seed 0."""
    config = WorldConfig(map_name=map_name, slip=0.1)
    model = TabularModel.from_config(config)
    background = feature_matrix(model)
    demonstrations = simulate_demonstrations(config, "optimal", 15, seed=0)
    ids, counts = visited_states(demonstrations, model.state_index)
    return background, background[ids], counts.astype(np.float64)


def large_case() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A 16x16-sized random case: the 16x16 background, 229 random distinct states."""
    model = TabularModel.from_config(WorldConfig(map_name="16x16", slip=0.1))
    background = feature_matrix(model)
    rng = np.random.default_rng(3)
    ids = np.sort(rng.choice(len(background), 229, replace=False))
    return background, background[ids], rng.integers(1, 7, len(ids)).astype(np.float64)


def fast_and_generic(
    network: RewardNetwork, background: np.ndarray, rows: np.ndarray, weights: np.ndarray
) -> tuple[np.ndarray, np.ndarray, float, float]:
    """(fast values, generic values, fast base value, generic base value)."""
    fast = attribute_reward(network, background, rows, weights, pair_rewards=network.pair_rewards)
    generic = attribute_reward(network, background, rows, weights)
    return fast.values, generic.values, fast.base_value, generic.base_value


@pytest.mark.parametrize("shape_name", sorted(SHAPES))
@pytest.mark.parametrize("map_name", ["4x4", "8x8", "16x16 random"])
def test_fast_path_equals_generic_path(map_name: str, shape_name: str) -> None:
    network = random_network(SHAPES[shape_name])
    case = large_case() if map_name == "16x16 random" else round_case(map_name)
    fast, generic, fast_base, generic_base = fast_and_generic(network, *case)
    np.testing.assert_allclose(fast, generic, rtol=0, atol=1e-12)
    assert fast_base == generic_base
    gap = fast.sum(axis=1) - (network(case[1]) - fast_base)
    assert np.abs(gap).max() < 1e-12


@pytest.mark.numba_compile
@pytest.mark.parametrize("shape_name", sorted(SHAPES))
@pytest.mark.parametrize("map_name", ["4x4", "8x8", "16x16 random"])
def test_fast_path_equals_shap_exact(map_name: str, shape_name: str) -> None:
    """shap against the whole background; on the larger maps for a few rows (a row's values
    do not depend on the other rows), since shap evaluates 32 x background rows per row."""
    network = random_network(SHAPES[shape_name], seed=1)
    background, rows, weights = large_case() if map_name == "16x16 random" else round_case(map_name)
    fast = attribute_reward(network, background, rows, weights, pair_rewards=network.pair_rewards)
    some = slice(None) if map_name == "4x4" else np.linspace(0, len(rows) - 1, 6).astype(int)
    exact, base_value = shap_exact_values(network, background, rows[some])
    np.testing.assert_allclose(fast.values[some], exact, rtol=0, atol=1e-12)
    assert fast.base_value == pytest.approx(base_value, abs=1e-12)


@pytest.mark.parametrize("shape_name", sorted(SHAPES))
def test_fallbacks_give_the_same_values(shape_name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """Coalition by coalition (codes would overflow) and by sorting (large code ranges)."""
    network = random_network(SHAPES[shape_name], seed=2)
    background, rows, _ = round_case("8x8")
    reference = direct_shapley_values(network, background, rows)[0]
    for name in ("MAX_CODE", "DENSE_CODES"):
        with monkeypatch.context() as patch:
            patch.setattr(composite, name, 1)
            for pairs in (None, network.pair_rewards):
                values = direct_shapley_values(network, background, rows, pair_rewards=pairs)[0]
                np.testing.assert_allclose(values, reference, rtol=0, atol=1e-12)


def test_pair_rewards_equal_the_network_on_built_rows() -> None:
    """Any split of the columns: the rows' rewards, terminal rows from either part."""
    network = random_network(SHAPES["people"], seed=4)
    rng = np.random.default_rng(5)
    for mask in ([True, False, True, False, False], [False, True, True, True, True]):
        mask = np.array(mask)
        first = rng.integers(0, 3, (7, mask.sum())).astype(np.float64)
        second = rng.integers(0, 3, (9, (~mask).sum())).astype(np.float64)
        fi, si = rng.integers(0, 7, 50), rng.integers(0, 9, 50)
        rows = np.empty((50, 5))
        rows[:, mask], rows[:, ~mask] = first[fi], second[si]
        got = network.pair_rewards(first, second, mask)(fi, si)
        np.testing.assert_allclose(got, network(rows), rtol=0, atol=1e-13)


@pytest.mark.numba_compile
def test_generic_path_with_codes_past_int64() -> None:
    """Eight continuous features: the grid's codes overflow, coalition by coalition is exact."""
    rng = np.random.default_rng(6)
    background, rows = rng.normal(size=(250, 8)), rng.normal(size=(3, 8))
    w = rng.normal(size=8)

    def reward(x: np.ndarray) -> np.ndarray:
        return np.sin(x @ w) + x[:, 0] * x[:, 1]

    assert not composite.ValueGrid(background, rows).fits
    values, base_value = direct_shapley_values(reward, background, rows)
    exact, exact_base = shap_exact_values(reward, background, rows)
    np.testing.assert_allclose(values, exact, rtol=0, atol=1e-12)
    assert base_value == pytest.approx(exact_base, abs=1e-12)
