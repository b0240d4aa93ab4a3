"""Benchmark of reward learning (issues 3 and 11): time of one `learn_reward`, per map.

Prints one table: seconds of one `learn_reward` with the default (`people`) learner and the
loop's weights, iterations, ms per iteration, the learned policy's exact win rate and
timeout rate beside the optimum (so speed is never bought with an agent that stands still),
the `paper` learner's seconds and win rate on the same games, and the cost of one soft-VI +
visitation pass against a plain dense-numpy baseline of the same update (einsum over
`P[s, a, s']` and scipy's logsumexp), measured in the same run.
Run: `python -m benchmarks.run irl`. Targets: 4x4 ≤ 0.3 s (simulators' horizon) and
≤ 1 s with a 100-step demonstration; 8x8 ≤ 1 s; 16x16 ≤ 3 s (slip 0.1).
"""

from __future__ import annotations

import time

import numpy as np
from scipy.special import logsumexp

from engine.irl import learn_reward
from engine.irl.settings import IRLSettings
from engine.irl.soft_vi import expected_visitation, soft_value_iteration
from engine.irl.trainer import build_problem
from engine.loop.weights import demonstration_weights
from engine.planning import exact_evaluation, optimal_policy
from engine.simulation import play_episode, simulate_demonstrations
from engine.world.config import WorldConfig


def staying_demonstration(config: WorldConfig):
    """A valid 100-step demonstration: pressing "left" at the start cell (0, 0) keeps the
    agent against the wall and off the monster's track until the episode times out."""
    policy = np.zeros((config.world_map.ncells,) * 2, dtype=np.int64)
    demo = play_episode(config, policy, np.random.default_rng(0), demo_id="d099")
    assert demo.outcome == "timeout" and demo.length == config.max_steps, demo.outcome
    return demo


def baseline_pass(p: np.ndarray, reward: np.ndarray, p0: np.ndarray, horizon: int) -> np.ndarray:
    """Plain dense numpy: the same soft VI and forward pass, written the obvious way."""
    n_states = len(reward)
    v = np.zeros(n_states)
    policies = []
    for _ in range(horizon + 1):
        q = reward[:, None] + np.einsum("sat,t->sa", p, v)
        v = logsumexp(q, axis=1)
        policies.append(np.exp(q - v[:, None]))
    policies.reverse()
    d = p0.copy()
    total = d.copy()
    for t in range(horizon):
        d = np.einsum("s,sa,sat->t", d, policies[t], p)
        total += d
    return total


def our_pass(problem, reward: np.ndarray) -> np.ndarray:
    """The trainer's soft VI and forward pass."""
    model = problem.model
    values = soft_value_iteration(
        reward=reward, transitions=problem.dynamics, n_actions=4, horizon=problem.horizon
    )
    return expected_visitation(
        policy=values.policy,
        transitions=problem.dynamics,
        start_distribution=model.start_distribution,
    ).sum(axis=0)


def _time(fn, repeats: int) -> float:
    fn()
    start = time.perf_counter()
    for _ in range(repeats):
        fn()
    return (time.perf_counter() - start) / repeats


def run_case(name: str, config: WorldConfig, demos: list) -> dict:
    """One learn_reward of each learner, their exact results, and the pass-level comparison."""
    learn_reward(config, demos[:2], settings=IRLSettings(max_iterations=2, min_iterations=0))
    weights = demonstration_weights(demos, round_index=0)
    learned = learn_reward(config, demos, seed=0, weights=[weights[d.id] for d in demos])
    paper = learn_reward(config, demos, seed=0, settings=IRLSettings.paper())
    result = exact_evaluation(config, learned.policy)
    optimum = exact_evaluation(config, optimal_policy(config)).win_rate
    problem = build_problem(config, demos, IRLSettings())
    reward = np.append(learned.state_reward, 0.0)
    ours = _time(lambda: our_pass(problem, reward), 20)
    baseline = float("nan")
    if problem.model.n_states <= 600:  # dense P of 16x16 would be 170 MB
        dense = problem.model.P
        p0 = problem.model.start_distribution
        np.testing.assert_allclose(
            baseline_pass(dense, reward, p0, problem.horizon),
            our_pass(problem, reward),
            rtol=1e-8,
            atol=1e-9,
        )
        baseline = _time(lambda: baseline_pass(dense, reward, p0, problem.horizon), 5)
    return {
        "case": name,
        "states": problem.model.n_states,
        "T": learned.horizon,
        "seconds": learned.seconds,
        "iterations": learned.iterations,
        "ms/iter": 1e3 * learned.seconds / learned.iterations,
        "win": result.win_rate,
        "timeout": result.timeout_rate,
        "optimum": optimum,
        "paper s": paper.seconds,
        "paper win": exact_evaluation(config, paper.policy).win_rate,
        "pass ms": 1e3 * ours,
        "baseline pass ms": 1e3 * baseline,
        "speed-up": baseline / ours,
    }


def main() -> None:
    """Print the benchmark table."""
    rows = []
    small = WorldConfig()
    demos = simulate_demonstrations(small, "optimal", 15, 0)
    rows.append(run_case("4x4 slip 0, 15 opt", small, demos))
    rows.append(run_case("4x4 slip 0, +100st", small, [*demos[:14], staying_demonstration(small)]))
    for map_name in ("8x8", "16x16"):
        config = WorldConfig(map_name=map_name, slip=0.1)
        rows.append(
            run_case(f"{map_name} s.1", config, simulate_demonstrations(config, "optimal", 15, 0))
        )
    header = list(rows[0])
    print(" | ".join(f"{h:>9}" for h in header))
    for row in rows:
        cells = [f"{v:>9.3f}" if isinstance(v, float) else f"{v!s:>9}" for v in row.values()]
        print(" | ".join(cells))


if __name__ == "__main__":
    main()
