"""Maximum-causal-entropy IRL as pure functions on a tabular model (DESIGN §5).

Finite-horizon soft value iteration, the expected and the empirical state visitation, and
the causal-entropy dual `g(r)`. They are plain numpy/scipy and know nothing of networks, so
tests can check them against values computed by hand and the trainer can call them without
autograd: the dual's gradient w.r.t. the reward is a visitation difference, computed here.

Shapes use S states (the absorbing state included, last), A actions and a horizon of T steps,
so that time runs t = 0 ... T (T + 1 visited states s_0 ... s_T).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from engine.demonstrations import Demonstration
from engine.errors import DemonstrationError

Transitions = np.ndarray | sp.csr_matrix
"""`(S * A, S)` with row `s * A + a` holding P(. | s, a) (the model's layout), dense or CSR."""


@dataclass(frozen=True, eq=False)
class Dynamics:
    """Transitions rearranged once for the two passes (prepare with `prepare_dynamics`).

    Attributes:
        by_action: `(A * S, S)`, row `a * S + s` holding P(. | s, a): one mat-vec gives
            `Σ_s' P(s' | s, a) V(s')` as an `(A, S)` array whose rows are contiguous.
        by_action_t: its transpose `(S, A * S)` (CSR when sparse) for the forward pass.
        n_states, n_actions: S and A.
    """

    by_action: np.ndarray | sp.csr_matrix
    by_action_t: np.ndarray | sp.csr_matrix
    n_states: int
    n_actions: int


def prepare_dynamics(
    transitions: Transitions, *, n_actions: int, dense: bool | None = None
) -> Dynamics:
    """Rearrange model-layout transitions `(S * A, S)` into a `Dynamics`.

    `dense=None` keeps the input's kind; True or False converts. Sparse pays off from a
    few hundred states on (16x16: 2305 states, dense P would be 170 MB).
    """
    n_rows, n_states = transitions.shape
    if n_rows != n_states * n_actions:
        raise ValueError(
            f"transitions must have shape (S * A, S) = ({n_states * n_actions}, {n_states}), "
            f"got {transitions.shape}"
        )
    order = (np.arange(n_states)[None, :] * n_actions + np.arange(n_actions)[:, None]).ravel()
    sparse = sp.issparse(transitions) if dense is None else not dense
    if sparse:
        by_action = sp.csr_matrix(transitions)[order]
        return Dynamics(by_action, by_action.T.tocsr(), n_states, n_actions)
    full = transitions.toarray() if sp.issparse(transitions) else np.asarray(transitions)
    by_action = np.ascontiguousarray(full[order], dtype=np.float64)
    return Dynamics(by_action, np.ascontiguousarray(by_action.T), n_states, n_actions)


def _as_dynamics(transitions: Transitions | Dynamics, n_actions: int) -> Dynamics:
    if isinstance(transitions, Dynamics):
        if transitions.n_actions != n_actions:
            raise ValueError(f"dynamics have {transitions.n_actions} actions, not {n_actions}")
        return transitions
    return prepare_dynamics(transitions, n_actions=n_actions)


@dataclass(frozen=True)
class SoftValues:
    """Result of `soft_value_iteration` (arrays are views in `(t, s, a)` index order).

    Attributes:
        q: `Q[t, s, a]`, shape `(T + 1, S, A)`.
        v: `V[t, s]`, shape `(T + 1, S)`; `V[t] = logsumexp_a Q[t]`.
        policy: `π[t, s, a] = exp(Q[t, s, a] − V[t, s])`, shape `(T + 1, S, A)`.
    """

    q: np.ndarray
    v: np.ndarray
    policy: np.ndarray


def soft_value_iteration(
    *, reward: np.ndarray, transitions: Transitions | Dynamics, n_actions: int, horizon: int
) -> SoftValues:
    """Finite-horizon soft value iteration (the backward pass of MCE IRL).

    `Q_t(s, a) = r(s) + Σ_s' P(s' | s, a) V_{t+1}(s')` with `V_{T+1} = 0`,
    `V_t(s) = logsumexp_a Q_t(s, a)` and `π_t(a | s) = exp(Q_t(s, a) − V_t(s))`, for
    t = T ... 0 (Ziebart 2010, the soft Bellman backup of maximum causal entropy).

    Args:
        reward: `r[s]`, shape `(S,)` (the absorbing state's entry is the caller's anchor, 0).
        transitions: `(S * A, S)` dense or CSR in the model's layout (row `s * A + a` is
            P(. | s, a)), or a `Dynamics` from `prepare_dynamics` (faster when repeated).
        n_actions: A.
        horizon: T >= 0, the number of steps; the result has T + 1 time slices.
    """
    reward = np.asarray(reward, dtype=np.float64)
    dynamics = _as_dynamics(transitions, n_actions)
    n_states = dynamics.n_states
    if reward.shape != (n_states,):
        raise ValueError(f"reward must have shape ({n_states},), got {reward.shape}")
    if horizon < 0:
        raise ValueError(f"horizon must be >= 0, got {horizon}")
    # Computed action-major, (A, S) per step, so that the max and sum over actions are
    # element-wise operations on contiguous rows; exposed as (t, s, a) views.
    q = np.empty((horizon + 1, n_actions, n_states))
    policy = np.empty_like(q)
    v = np.empty((horizon + 1, n_states))
    next_v = np.zeros(n_states)
    for t in range(horizon, -1, -1):
        q_t, pi_t = q[t], policy[t]
        q_t[...] = (dynamics.by_action @ next_v).reshape(n_actions, n_states)
        q_t += reward
        best = np.maximum.reduce(q_t, axis=0)
        np.subtract(q_t, best, out=pi_t)
        np.exp(pi_t, out=pi_t)
        total = np.add.reduce(pi_t, axis=0)
        pi_t /= total
        np.log(total, out=total)
        np.add(best, total, out=v[t])
        next_v = v[t]
    return SoftValues(q=q.transpose(0, 2, 1), v=v, policy=policy.transpose(0, 2, 1))


def expected_visitation(
    *,
    policy: np.ndarray,
    transitions: Transitions | Dynamics,
    start_distribution: np.ndarray,
) -> np.ndarray:
    """Expected state visitation `D[t, s]` of a time-dependent policy (the forward pass).

    `D_0 = p0` and `D_{t+1}(s') = Σ_{s,a} D_t(s) π_t(a | s) P(s' | s, a)` for t < T, so
    every row sums to 1 and the whole array to T + 1.

    Args:
        policy: `π[t, s, a]`, shape `(T + 1, S, A)` (its last slice is not needed).
        transitions: as in `soft_value_iteration`.
        start_distribution: `p0[s]`, shape `(S,)`.

    Returns:
        `D[t, s]`, shape `(T + 1, S)`.
    """
    n_steps, n_states, n_actions = policy.shape
    dynamics = _as_dynamics(transitions, n_actions)
    if dynamics.n_states != n_states or np.shape(start_distribution) != (n_states,):
        raise ValueError(
            f"policy {policy.shape}, start distribution {np.shape(start_distribution)} and "
            f"{dynamics.n_states}-state dynamics do not fit"
        )
    visits = np.empty((n_steps, n_states))
    visits[0] = start_distribution
    for t in range(n_steps - 1):
        # flat[a * S + s] = D_t(s) π_t(a | s), the action-major layout of `Dynamics`.
        flat = (policy[t].T * visits[t]).reshape(-1)
        visits[t + 1] = dynamics.by_action_t @ flat
    return visits


def demonstration_horizon(demonstrations: Sequence[Demonstration], max_steps: int) -> int:
    """The horizon T: steps of the longest demonstration, at most `max_steps` (DESIGN §5)."""
    if not demonstrations:
        raise DemonstrationError("there are no demonstrations to learn from")
    return min(max(d.length for d in demonstrations), max_steps)


def empirical_visitation(
    *,
    state_sequences: Sequence[Sequence[int]],
    n_states: int,
    horizon: int,
    weights: Sequence[float] | None = None,
) -> np.ndarray:
    """Visit counts `c[s] = Σ_i w_i c_i[s]` of the demonstrations, padded to the horizon, `(S,)`.

    Each sequence holds the state indices s_0 ... s_L of one demonstration (L <= T steps);
    one that ends early continues in the absorbing state (index S − 1) until s_T, so each
    demonstration contributes T + 1 visits (times its weight) and the counts sum to
    W · (T + 1) with W = Σ_i w_i (N when `weights` is None: all 1). Divide by W for the
    empirical visitation that `expected_visitation` is compared with.
    """
    if weights is not None and len(weights) != len(state_sequences):
        raise ValueError(
            f"{len(weights)} weights for {len(state_sequences)} demonstrations: give one each"
        )
    counts = np.zeros(n_states)
    for i, states in enumerate(state_sequences):
        states = np.asarray(states, dtype=np.int64)
        if len(states) > horizon + 1:
            raise ValueError(
                f"a demonstration visits {len(states)} states but the horizon allows {horizon + 1}"
            )
        weight = 1.0 if weights is None else float(weights[i])
        np.add.at(counts, states, weight)
        counts[n_states - 1] += weight * (horizon + 1 - len(states))
    return counts


def dual_objective(
    *,
    reward: np.ndarray,
    counts: np.ndarray,
    n_demonstrations: float,
    values: SoftValues,
    start_distribution: np.ndarray,
) -> float:
    """The maximum-causal-entropy dual `g(r) = Σ_demos Σ_t r(s_t) − N · Σ_s p0(s) V_0(s)`.

    With weighted demonstrations each demonstration's terms count `w_i` times and N is
    W = Σ_i w_i.

    Args:
        reward: `r[s]`, shape `(S,)`.
        counts: `(S,)` padded visit counts from `empirical_visitation` (sum W · (T + 1)).
        n_demonstrations: N (W with weights).
        values: the soft values of `reward` at the same horizon.
        start_distribution: `p0[s]`, shape `(S,)`.

    Its gradient w.r.t. `r` is `counts − N · Σ_t D[t]` (empirical minus expected visitation);
    the trainer reports `−g / N` as its loss.
    """
    return float(reward @ counts - n_demonstrations * (start_distribution @ values.v[0]))
