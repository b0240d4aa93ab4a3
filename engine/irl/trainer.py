"""`learn_reward`: Deep Maximum-Entropy IRL on the tabular model (DESIGN §5).

Each iteration evaluates the network on all non-absorbing states in one batch, runs soft
value iteration and the visitation forward pass in numpy/scipy (no autograd through them),
and backpropagates `−r · (D_emp − D_exp) / N` through the network only: the gradient of the
dual w.r.t. the reward is exactly the visitation difference, so this is the dual's gradient
at a fraction of the cost of differentiating the value iteration. The loss adds the
smoothness prior `λ · Σ (r(s) − mean r)²` over the non-terminal states
(`IRLSettings.reward_spread`, documented there).
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from engine.demonstration_checks import validate_demonstrations
from engine.demonstrations import Demonstration
from engine.errors import Cancelled, DemonstrationError
from engine.features import feature_matrix
from engine.irl.network import RewardNetwork, build_torch_network
from engine.irl.result import LearnedReward
from engine.irl.reward_shape import terminal_rows
from engine.irl.settings import IRLSettings
from engine.irl.soft_vi import (
    Dynamics,
    SoftValues,
    demonstration_horizon,
    dual_objective,
    empirical_visitation,
    expected_visitation,
    prepare_dynamics,
    soft_value_iteration,
)
from engine.model import TabularModel
from engine.planning import greedy_actions
from engine.world.config import WorldConfig

ProgressCallback = Callable[[int, float], None]
StopCheck = Callable[[], bool]


@dataclass(frozen=True)
class IRLProblem:
    """The fixed numbers of one reward-learning run.

    Attributes:
        model: the world's tabular model.
        features: `(S − 1, 5)` features of the non-absorbing states.
        dynamics: the transitions, dense or CSR by `IRLSettings.dense_state_limit`.
        counts: `(S,)` padded empirical visit counts `Σ_i w_i c_i`, summing to W · (T + 1).
        n_demonstrations: N.
        total_weight: W = Σ_i w_i (N when every weight is 1).
        horizon: T.
        terminal: `(S − 1,)` the terminal rows, as the reward reads them off the features.
    """

    model: TabularModel
    features: np.ndarray
    dynamics: Dynamics
    counts: np.ndarray
    n_demonstrations: int
    total_weight: float
    horizon: int
    terminal: np.ndarray


def check_same_map(config: WorldConfig, demonstrations: Sequence[Demonstration]) -> None:
    """Raise `DemonstrationError` if a demonstration visits cells this map cannot have.

    Runs before the step-by-step check so that a demonstration recorded on another map is
    reported as such rather than as an odd impossible move.
    """
    world_map = config.world_map
    track = set(world_map.track)
    for demo in demonstrations:
        for k, (agent, monster) in enumerate(demo.states()):
            if not 0 <= agent < world_map.ncells or monster not in track:
                what = (
                    f"agent cell {agent} is outside the map"
                    if not 0 <= agent < world_map.ncells
                    else f"monster cell {monster} is not on the monster track {world_map.track}"
                )
                raise DemonstrationError(
                    f"demonstration {demo.id!r}, state {k}: {what}; is it from another map "
                    f"than {config.map_name}?"
                )


def check_weights(weights: Sequence[float] | None, n: int) -> list[float] | None:
    """The weights as floats, or ValueError naming the problem (one per game, each >= 0,
    at least one > 0)."""
    if weights is None:
        return None
    values = [float(w) for w in weights]
    if len(values) != n:
        raise ValueError(f"give one weight per demonstration: {len(values)} for {n}")
    bad = [w for w in values if not (np.isfinite(w) and w >= 0)]
    if bad:
        raise ValueError(f"weights must be finite numbers >= 0, got {bad[0]!r}")
    if sum(values) <= 0:
        raise ValueError("at least one demonstration must weigh more than 0")
    return values


def build_problem(
    config: WorldConfig,
    demonstrations: Sequence[Demonstration],
    settings: IRLSettings,
    weights: Sequence[float] | None = None,
) -> IRLProblem:
    """Check the demonstrations and gather what every iteration needs.

    A game of weight 0 adds nothing to the visitation and does not set the horizon.
    """
    demos = list(demonstrations)
    if not demos:
        raise DemonstrationError("there are no demonstrations to learn from")
    values = check_weights(weights, len(demos))
    check_same_map(config, demos)
    validate_demonstrations(config, demos)
    if values is not None:
        kept = [(d, w) for d, w in zip(demos, values, strict=True) if w > 0]
        demos, values = [d for d, _ in kept], [w for _, w in kept]
    model = TabularModel.from_config(config)
    horizon = demonstration_horizon(demos, config.max_steps)
    sequences = [[model.state_index(a, m) for a, m in d.states()] for d in demos]
    counts = empirical_visitation(
        state_sequences=sequences, n_states=model.n_states, horizon=horizon, weights=values
    )
    dynamics = prepare_dynamics(
        model.transitions,
        n_actions=model.n_actions,
        dense=model.n_states <= settings.dense_state_limit,
    )
    features = feature_matrix(model)
    terminal = terminal_rows(features)
    if not np.array_equal(terminal, model.terminal[:-1]):  # pragma: no cover - a map bug
        raise AssertionError("the features do not tell the terminal states apart on this map")
    return IRLProblem(
        model=model,
        features=features,
        dynamics=dynamics,
        counts=counts,
        n_demonstrations=len(demos),
        total_weight=float(len(demos)) if values is None else float(sum(values)),
        horizon=horizon,
        terminal=terminal,
    )


@contextlib.contextmanager
def _single_thread() -> Iterator[None]:
    """One torch thread and one BLAS thread while training: deterministic, and polite."""
    import torch

    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        try:
            from threadpoolctl import threadpool_limits
        except ImportError:  # pragma: no cover - optional; small mat-vecs are serial anyway
            limits: contextlib.AbstractContextManager = contextlib.nullcontext()
        else:
            limits = threadpool_limits(limits=1)
        with limits:
            yield
    finally:
        torch.set_num_threads(before)


def learn_reward(
    config: WorldConfig,
    demonstrations: Sequence[Demonstration],
    *,
    seed: int = 0,
    settings: IRLSettings | None = None,
    weights: Sequence[float] | None = None,
    progress: ProgressCallback | None = None,
    should_stop: StopCheck | None = None,
) -> LearnedReward:
    """Learn a state reward from demonstrations with Deep MaxEnt IRL, and plan on it.

    `weights` gives one weight >= 0 per demonstration (None: all 1): the empirical
    visitation is `Σ_i w_i c_i / Σ_i w_i`, so a game of weight 0 is left out and one of
    weight 3 counts three times (DESIGN §5, `engine.loop.weights.demonstration_weights`).
    Deterministic for a given `seed`. `progress(iteration, loss)` is called at most every
    `settings.progress_interval` seconds and on the last iteration; `should_stop()` is
    polled between iterations and, when true, raises `engine.errors.Cancelled`.

    Raises:
        DemonstrationError: no demonstrations, one from another map, or an impossible step
            (the message names the demonstration and the step).
        ValueError: weights that are not one per demonstration, each >= 0, not all 0.
    """
    settings = settings or IRLSettings()
    problem = build_problem(config, demonstrations, settings, weights)
    import torch

    started = time.perf_counter()
    with _single_thread(), torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        network = build_torch_network(settings.hidden_size)
        curve, reward, q0 = _train(problem, network, settings, progress, should_stop)
        trained = RewardNetwork.from_torch(network, settings.shape)
    model = problem.model
    policy = model.policy_table(greedy_actions(q0[:-1]))
    state_reward = reward[:-1].copy()
    state_reward.setflags(write=False)
    return LearnedReward(
        policy=policy,
        state_reward=state_reward,
        loss_curve=curve,
        settings=settings,
        seconds=time.perf_counter() - started,
        iterations=len(curve),
        horizon=problem.horizon,
        network_state=trained.state_dict(),
        network=trained,
    )


def dual_gradient(problem: IRLProblem, values: SoftValues) -> np.ndarray:
    """The gradient of the dual per unit weight, `∂(g / W) / ∂r(s)`, shape `(S,)`.

    `Σ_i w_i c_i / Σ_i w_i − Σ_t D_t`: the weighted empirical visitation minus the expected
    visitation of the soft policy of `values` from the start distribution (DESIGN §5). The
    trainer ascends exactly this; a test checks it against finite differences of the dual.
    """
    expected = expected_visitation(
        policy=values.policy,
        transitions=problem.dynamics,
        start_distribution=problem.model.start_distribution,
    ).sum(axis=0)
    return problem.counts / problem.total_weight - expected


def _train(
    problem: IRLProblem,
    network: object,
    settings: IRLSettings,
    progress: ProgressCallback | None,
    should_stop: StopCheck | None,
) -> tuple[list[float], np.ndarray, np.ndarray]:
    """The Adam loop; returns the loss curve, the final reward `(S,)` and its `Q_0[s, a]`."""
    import torch

    model = problem.model
    inputs = torch.from_numpy(problem.features)
    optimizer = torch.optim.AdamW(
        network.parameters(),
        lr=settings.learning_rate,
        weight_decay=settings.weight_decay,
        fused=True,
    )
    n = problem.total_weight
    shape = settings.shape
    terminal_t = torch.from_numpy(problem.terminal)
    ordinary = ~model.terminal[:-1]  # the non-terminal, non-absorbing states
    ordinary_t = torch.from_numpy(ordinary)
    tolerance = settings.tolerance * (problem.horizon + 1)
    curve: list[float] = []
    best: list[float] = []  # best loss so far, per iteration
    last_report = -np.inf
    reward = np.zeros(model.n_states)
    for iteration in range(1, settings.max_iterations + 1):
        if should_stop is not None and should_stop():
            raise Cancelled(f"reward learning was cancelled at iteration {iteration}")
        live_reward = shape(network(inputs)[:, 0], terminal_t)
        reward[:-1] = live_reward.detach().numpy()
        values = soft_value_iteration(
            reward=reward,
            transitions=problem.dynamics,
            n_actions=model.n_actions,
            horizon=problem.horizon,
        )
        loss = (
            -dual_objective(
                reward=reward,
                counts=problem.counts,
                n_demonstrations=n,
                values=values,
                start_distribution=model.start_distribution,
            )
            / n
        )
        if settings.reward_spread:
            spread = reward[:-1][ordinary]
            loss += settings.reward_spread * float(((spread - spread.mean()) ** 2).sum())
        curve.append(loss)
        best.append(min(loss, best[-1]) if best else loss)
        done = iteration == settings.max_iterations or (
            iteration >= max(settings.min_iterations, settings.patience + 1)
            and best[-1 - settings.patience] - best[-1] < tolerance
        )
        now = time.perf_counter()
        if progress is not None and (done or now - last_report >= settings.progress_interval):
            progress(iteration, loss)
            last_report = now
        if done:
            return curve, reward.copy(), values.q[0]
        gradient = torch.from_numpy(dual_gradient(problem, values)[:-1])
        optimizer.zero_grad(set_to_none=True)
        surrogate = -(live_reward * gradient).sum()
        if settings.reward_spread:
            spread = live_reward[ordinary_t]
            surrogate = surrogate + settings.reward_spread * ((spread - spread.mean()) ** 2).sum()
        surrogate.backward()
        optimizer.step()
    raise AssertionError("unreachable: the last iteration always stops")  # pragma: no cover
