"""The agent's exact win rate for many stored policies at once (the study report's figure).

`engine.planning.exact_evaluation` follows one policy's Markov chain for `max_steps` steps
(~5 ms on the 4x4 map); a report of 200 participants with 3 rounds each would spend seconds
on that. Here the chains of K policies are one block-diagonal sparse matrix, so the same
`max_steps` matrix-vector products cover all of them:

    dist_{t+1} = C^T (dist_t ⊙ live),   won += Σ_{s: goal} dist_{t+1}[s]

per block, exactly the sum `exact_evaluation` forms (its win rate, to rounding).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import scipy.sparse as sp

from engine.model import OUTCOME_CODES, TabularModel
from engine.planning import validate_policy
from engine.world.config import WorldConfig

BATCH = 64
"""Policies per block-diagonal chain (bounds the matrix's size on large maps)."""


def exact_win_rates(config: WorldConfig, policies: Sequence[np.ndarray]) -> list[float]:
    """The exact win rate of each policy table `policy[agent, monster]` in `config`'s world
    within its step limit, in order (each clipped to [0, 1])."""
    if not policies:
        return []
    model = TabularModel.from_config(config)
    live = ~model.terminal
    live[model.absorbing] = False
    goal = model.outcome_code == OUTCOME_CODES["goal"]
    out: list[float] = []
    for start in range(0, len(policies), BATCH):
        batch = policies[start : start + BATCH]
        k = len(batch)
        chains = [
            model.policy_transitions(validate_policy(config, policy)).T.tocsr() for policy in batch
        ]
        chain = sp.block_diag(chains, format="csr")
        live_all = np.tile(live, k)
        goal_all = np.tile(goal, k)
        dist = np.tile(model.start_distribution, k)
        won = np.zeros(k)
        for _ in range(config.max_steps):
            dist = chain @ np.where(live_all, dist, 0.0)
            won += np.where(goal_all, dist, 0.0).reshape(k, -1).sum(axis=1)
        out.extend(float(min(1.0, max(0.0, w))) for w in won)
    return out


def optimal_win_rate(config: WorldConfig) -> float:
    """The exact win rate of the optimal policy (planning on the true reward)."""
    from engine.planning import optimal_policy

    return exact_win_rates(config, [optimal_policy(config)])[0]
