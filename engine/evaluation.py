"""`evaluate_policy`: sampled episodes of a policy, vectorised over episodes (DESIGN §6).

The policy's Markov chain on the tabular model is turned into a padded successor table
(cumulative probabilities and next states per state), so one step of every running episode
is a handful of numpy operations; the env's step loop is the reference it is checked against.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from engine.errors import Cancelled
from engine.evaluation_result import EvaluationResult, evaluation_work_problem
from engine.model import OUTCOME_CODES, TabularModel
from engine.planning import validate_policy
from engine.world.config import WorldConfig


@dataclass(frozen=True)
class _SuccessorTable:
    """Per state: cumulative probabilities `(S, K)` and next states `(S, K)` of a policy."""

    cumulative: np.ndarray
    successors: np.ndarray


def _successor_table(model: TabularModel, policy: np.ndarray) -> _SuccessorTable:
    chain = model.policy_transitions(policy)
    counts = np.diff(chain.indptr)
    width = int(counts.max())
    n = model.n_states
    successors = np.repeat(np.arange(n)[:, None], width, axis=1)
    rows = np.repeat(np.arange(n), counts)
    cols = np.arange(chain.nnz) - np.repeat(chain.indptr[:-1], counts)
    successors[rows, cols] = chain.indices
    probs = np.zeros((n, width))
    probs[rows, cols] = chain.data
    cumulative = np.cumsum(probs, axis=1)
    cumulative[:, -1] = 1.0 + 1e-12  # guard against rounding: the last bucket takes the rest
    # Pad with the last real successor so a draw past the cumulative sum stays valid.
    last = successors[np.arange(n), counts - 1]
    mask = np.arange(width)[None, :] >= counts[:, None]
    successors[mask] = np.repeat(last, width)[mask.ravel()]
    return _SuccessorTable(cumulative, successors)


def evaluate_policy(
    config: WorldConfig,
    policy: np.ndarray,
    episodes: int = 1000,
    seed: int = 0,
    *,
    should_stop: Callable[[], bool] | None = None,
    progress: Callable[[float], None] | None = None,
) -> EvaluationResult:
    """Sample `episodes` episodes of `policy[agent, monster]` with the ground-truth reward.

    Returns mean return and outcome rates; deterministic for a seed. Every episode advances
    together one step at a time, so the work is done in chunks of one step: `should_stop()`
    is asked before each (true raises `engine.errors.Cancelled`: a stage stops within one
    step of every running episode), and `progress(fraction of the steps)` follows them.
    Raises ValueError when `episodes` x `max_steps` is more than `MAX_EVALUATION_STEPS`.
    """
    if isinstance(episodes, bool) or not isinstance(episodes, int | np.integer) or episodes < 1:
        raise ValueError(f"episodes must be a positive whole number, got {episodes!r}")
    problem = evaluation_work_problem(int(episodes), config.max_steps)
    if problem is not None:
        raise ValueError(problem)
    policy = validate_policy(config, policy)
    model = TabularModel.from_config(config)
    table = _successor_table(model, policy)
    rng = np.random.default_rng(seed)
    start_cdf = np.cumsum(model.start_distribution)
    state = np.minimum(
        np.searchsorted(start_cdf, rng.random(episodes), side="right"), model.n_states - 1
    )
    returns = np.zeros(episodes)
    outcome = np.zeros(episodes, dtype=np.int8)  # 0 = still running or timeout
    running = np.arange(episodes)
    reward, codes = model.entry_reward, model.outcome_code
    for step in range(config.max_steps):
        if running.size == 0:
            break
        if should_stop is not None and should_stop():
            raise Cancelled("the evaluation was stopped")
        if progress is not None:
            progress(step / config.max_steps)
        s = state[running]
        draws = rng.random(running.size)
        k = (draws[:, None] >= table.cumulative[s]).sum(axis=1)
        nxt = table.successors[s, k]
        returns[running] += reward[nxt]
        ended = codes[nxt]
        state[running] = nxt
        finished = ended > 0
        outcome[running[finished]] = ended[finished]
        running = running[~finished]
    counts = np.bincount(outcome, minlength=4) / episodes
    return EvaluationResult(
        mean_return=float(returns.mean()),
        win_rate=float(counts[OUTCOME_CODES["goal"]]),
        eaten_rate=float(counts[OUTCOME_CODES["eaten"]]),
        hole_rate=float(counts[OUTCOME_CODES["hole"]]),
        timeout_rate=float(counts[0]),
        episodes=int(episodes),
    )
