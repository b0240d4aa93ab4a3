"""The `people` learner (DESIGN §5, issue 11): time never pays, and weighted games.

These are the properties that keep an agent trained on people's games from standing still:
every ordinary state costs, terminal states are free, the absorbing state is 0, the reward
is still a function of the five features, and the trainer ascends exactly the weighted
dual's gradient.
"""

from __future__ import annotations

import numpy as np
import pytest

from engine.features import feature_matrix
from engine.irl import IRLSettings, learn_reward
from engine.irl.reward_shape import terminal_rows
from engine.irl.soft_vi import dual_objective, soft_value_iteration
from engine.irl.trainer import build_problem, dual_gradient
from engine.model import TabularModel
from engine.planning import exact_evaluation
from engine.simulation import simulate_demonstrations
from engine.world.config import WorldConfig

QUICK = IRLSettings(max_iterations=40, min_iterations=40)


@pytest.mark.parametrize("map_name", ["4x4", "8x8", "16x16"])
def test_terminal_states_are_read_off_the_features(map_name: str) -> None:
    model = TabularModel.from_config(WorldConfig(map_name=map_name))
    assert np.array_equal(terminal_rows(feature_matrix(model)), model.terminal[:-1])


def test_time_never_pays_and_terminal_states_stay_free() -> None:
    config = WorldConfig(slip=0.1)
    demos = simulate_demonstrations(config, "naive", 15, 3)
    learned = learn_reward(config, demos, seed=1, settings=QUICK)
    model = TabularModel.from_config(config)
    ordinary = ~model.terminal[:-1]
    assert np.all(learned.state_reward[ordinary] < 0)
    bound = QUICK.reward_bound
    assert np.all(np.abs(learned.state_reward[~ordinary]) < bound)
    assert np.all(learned.state_reward[ordinary] > -QUICK.ordinary_bound)
    # The reward SHAP explains is the one planned with, from the features alone.
    features = feature_matrix(model)
    np.testing.assert_allclose(learned.reward_function(features), learned.state_reward)
    # A feature row that is not terminal is never rewarded, whatever else it holds.
    rows = np.random.default_rng(0).uniform(0.05, 1.0, size=(200, 5))
    assert np.all(learned.reward_function(rows) < 0)


def test_on_a_persons_games_the_paper_learner_stands_still_and_people_does_not() -> None:
    """The hand-played failure of issue 11 in miniature: a person's 15 games with waits,
    wrong keys, careless games and one 100-step stall. The paper's free-sign reward pays for
    waiting and its agent stands until time runs out; the people learner's does not."""
    from engine.loop.weights import demonstration_weights
    from engine.simulated_people import Person, simulate_people

    assert not IRLSettings.paper().time_never_pays and IRLSettings().time_never_pays
    config = WorldConfig()
    games = simulate_people(config, 15, 0, person=Person(stalled_games=1))
    paper = learn_reward(config, games, seed=0, settings=IRLSettings.paper())
    assert exact_evaluation(config, paper.policy).timeout_rate == pytest.approx(1.0)
    weights = demonstration_weights(games, round_index=0)
    people = learn_reward(config, games, seed=0, weights=[weights[g.id] for g in games])
    result = exact_evaluation(config, people.policy)
    assert result.timeout_rate < 1e-6 and result.win_rate > 0.8


def _loss(problem, reward: np.ndarray) -> float:  # type: ignore[no-untyped-def]
    values = soft_value_iteration(
        reward=reward,
        transitions=problem.dynamics,
        n_actions=problem.model.n_actions,
        horizon=problem.horizon,
    )
    g = dual_objective(
        reward=reward,
        counts=problem.counts,
        n_demonstrations=problem.total_weight,
        values=values,
        start_distribution=problem.model.start_distribution,
    )
    return g / problem.total_weight


def test_the_trainers_gradient_is_the_weighted_visitation_difference() -> None:
    """Finite differences of the weighted dual equal `Σ w_i c_i / Σ w_i − Σ D` (with slip,
    where this is not the gradient of the log-likelihood). A trainer that dropped the start
    distribution's term, or ignored the weights, fails here."""
    config = WorldConfig(slip=0.1)
    demos = simulate_demonstrations(config, "naive", 6, 5)
    weights = [3.0, 0.3, 1.0, 0.0, 2.0, 0.5]
    problem = build_problem(config, demos, IRLSettings(), weights)
    rng = np.random.default_rng(1)
    reward = np.append(rng.normal(0.0, 2.0, problem.model.n_states - 1), 0.0)
    values = soft_value_iteration(
        reward=reward,
        transitions=problem.dynamics,
        n_actions=problem.model.n_actions,
        horizon=problem.horizon,
    )
    analytic = dual_gradient(problem, values)
    step = 1e-5
    numeric = np.empty(problem.model.n_states - 1)
    for s in range(len(numeric)):
        up, down = reward.copy(), reward.copy()
        up[s] += step
        down[s] -= step
        numeric[s] = (_loss(problem, up) - _loss(problem, down)) / (2 * step)
    np.testing.assert_allclose(analytic[:-1], numeric, atol=1e-6)
    # The weighted empirical visitation, by hand.
    model = problem.model
    by_hand = np.zeros(model.n_states)
    kept = [(d, w) for d, w in zip(demos, weights, strict=True) if w > 0]
    horizon = max(d.length for d, _ in kept)
    for demo, w in kept:
        for agent, monster in demo.states():
            by_hand[model.state_index(agent, monster)] += w
        by_hand[-1] += w * (horizon + 1 - len(demo.states()))
    np.testing.assert_allclose(problem.counts, by_hand)
    assert problem.total_weight == pytest.approx(sum(weights))


def test_weights_change_what_is_learned_and_zero_leaves_a_game_out() -> None:
    config = WorldConfig()
    demos = simulate_demonstrations(config, "naive", 8, 2)
    plain = learn_reward(config, demos, seed=0, settings=QUICK)
    ones = learn_reward(config, demos, seed=0, settings=QUICK, weights=[1.0] * 8)
    np.testing.assert_array_equal(plain.state_reward, ones.state_reward)  # None means all 1
    without = learn_reward(config, demos[1:], seed=0, settings=QUICK)
    zero = learn_reward(config, demos, seed=0, settings=QUICK, weights=[0.0] + [1.0] * 7)
    np.testing.assert_allclose(zero.state_reward, without.state_reward)
    heavy = learn_reward(config, demos, seed=0, settings=QUICK, weights=[5.0] + [1.0] * 7)
    assert not np.allclose(heavy.state_reward, plain.state_reward)


@pytest.mark.parametrize(
    ("weights", "words"),
    [([1.0], "one weight per demonstration"), ([-1.0, 1.0], ">= 0"), ([0.0, 0.0], "more than 0")],
)
def test_bad_weights_are_refused(weights: list[float], words: str) -> None:
    config = WorldConfig()
    demos = simulate_demonstrations(config, "naive", 2, 0)
    with pytest.raises(ValueError, match=words):
        learn_reward(config, demos, settings=QUICK, weights=weights)


@pytest.mark.parametrize("map_name", ["8x8", "16x16"])
def test_larger_maps_from_fifteen_optimal_games(map_name: str) -> None:
    """Issue 11: ≥ 0.85 × the optimum on the mean of seeds 0-2, no seed under 0.70 ×
    (the paper learner measured 0.00 / 0.58 / 0.00 on 8x8 and 0.00 on 16x16: timeouts)."""
    from engine.planning import optimal_policy

    config = WorldConfig(map_name=map_name, slip=0.1)
    optimum = exact_evaluation(config, optimal_policy(config)).win_rate
    rates = []
    for seed in (0, 1, 2):
        demos = simulate_demonstrations(config, "optimal", 15, seed)
        result = exact_evaluation(config, learn_reward(config, demos, seed=seed).policy)
        assert result.timeout_rate < 0.05
        rates.append(result.win_rate)
    print(f"{map_name}: {np.round(rates, 3)} against optimum {optimum:.3f}")
    assert np.mean(rates) >= 0.85 * optimum
    assert min(rates) >= 0.70 * optimum
