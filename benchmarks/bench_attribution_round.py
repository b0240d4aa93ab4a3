"""Benchmark of the attribution stage against training on large maps (issue 23).

Run `python -m benchmarks.run attribution_round`. On 8x8 and 16x16 (slip 0.1, 15 optimal
games, seed 0, people learner) it times, warm and best of N in the same run: training
(`learn_reward`), then the exact Shapley values of the trained network three ways: coalition
by coalition with rows built for the network (the algorithm before issue 23), every distinct
composite row once (generic: any reward function), and that through
`RewardNetwork.pair_rewards` (what a round runs). Ratios are to training, so the machine's
load cancels. Then a warm 16x16 round through `run_round`, with its stage times.
Targets: attribution <= 0.5x training at 8x8 and 16x16; a warm 16x16 round <= 2 s.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np

TARGET_RATIO = 0.5
TARGET_ROUND_SECONDS = 2.0


def best_seconds(work: Callable[[], object], repeats: int) -> float:
    """Best wall time of `repeats` runs of `work` (after one warm-up run)."""
    work()
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        work()
        best = min(best, time.perf_counter() - start)
    return best


def per_coalition(network, background, rows, weights) -> object:
    """The pre-issue-23 algorithm: each coalition's composite rows built and evaluated alone
    (what the code does when the value grid's codes would overflow int64)."""
    from engine.attribution import attribute_reward, composite

    saved = composite.MAX_CODE
    composite.MAX_CODE = 1
    try:
        return attribute_reward(network, background, rows, weights)
    finally:
        composite.MAX_CODE = saved


def bench_map(map_name: str, repeats: int) -> list[str]:
    """Training and the three attributions on one map; table lines."""
    from engine.attribution import attribute_reward, visited_states
    from engine.features import feature_matrix
    from engine.irl import learn_reward
    from engine.model import TabularModel
    from engine.simulation import simulate_demonstrations
    from engine.world import WorldConfig

    config = WorldConfig(map_name=map_name, slip=0.1)
    demos = simulate_demonstrations(config, "optimal", 15, seed=0)
    learned = learn_reward(config, demos, seed=0)
    network = learned.network
    model = TabularModel.from_config(config)
    background = feature_matrix(model)
    ids, counts = visited_states(demos, model.state_index)
    rows, weights = background[ids], counts.astype(np.float64)

    def fast() -> object:
        return attribute_reward(
            network, background, rows, weights, pair_rewards=network.pair_rewards
        )

    reference = fast().values
    train = best_seconds(lambda: learn_reward(config, demos, seed=0), repeats)
    methods = {
        "per coalition (before)": lambda: per_coalition(network, background, rows, weights),
        "distinct rows, generic": lambda: attribute_reward(network, background, rows, weights),
        "distinct rows, pair_rewards": fast,
    }
    lines = [
        f"{map_name:<6} {len(background):>5} {len(rows):>5}  {'training (learn_reward)':<28} "
        f"{train:>7.3f} {1.0:>7.2f}x"
    ]
    for name, work in methods.items():
        error = float(np.abs(work().values - reference).max())
        seconds = best_seconds(work, repeats)
        ratio = seconds / train
        verdict = ""
        if work is fast:
            verdict = "meets" if ratio <= TARGET_RATIO else "MISSES"
            verdict += f" <= {TARGET_RATIO}x"
        lines.append(
            f"{map_name:<6} {len(background):>5} {len(rows):>5}  {name:<28} "
            f"{seconds:>7.3f} {ratio:>7.2f}x  {error:>8.1e}  {verdict}"
        )
    return lines


def round_seconds(repeats: int) -> list[tuple[float, dict]]:
    """(seconds, stage seconds) of warm 16x16 rounds 0 (15 optimal games, slip 0.1)."""
    from engine.loop.pipeline import run_round
    from engine.session import Session, WorldSettings
    from engine.simulation import simulate_demonstrations

    results = []
    for i in range(repeats + 1):
        world = WorldSettings(map_name="16x16", slip=0.1)
        session = Session(id=f"bench-{i}", name="bench", world=world)
        demos = simulate_demonstrations(world.to_config(), "optimal", 15, seed=i)
        session = session.changed(demonstrations=demos)
        start = time.perf_counter()
        done = run_round(session, save=lambda _s: None)
        seconds = time.perf_counter() - start
        if i:  # the first round pays imports and first calls
            results.append((seconds, dict(done.rounds[-1].pipeline.stage_seconds)))
    return results


def main() -> None:
    """Print the attribution-vs-training table, then the warm 16x16 rounds."""
    header = (
        f"{'map':<6} {'bg':>5} {'rows':>5}  {'what':<28} {'s':>7} {'/train':>8}  {'max|diff|':>8}"
    )
    print(header)
    print("-" * len(header))
    for map_name, repeats in (("8x8", 3), ("16x16", 2)):
        print("\n".join(bench_map(map_name, repeats)))
    print()
    for seconds, stages in round_seconds(3):
        parts = ", ".join(f"{k} {v:.2f}" for k, v in stages.items())
        verdict = "meets" if seconds <= TARGET_ROUND_SECONDS else "MISSES"
        print(
            f"warm 16x16 round 0 (15 optimal games): {seconds:.2f} s ({verdict} "
            f"<= {TARGET_ROUND_SECONDS:.0f} s); stages: {parts}"
        )


if __name__ == "__main__":
    main()
