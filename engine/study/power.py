"""`study power` (DESIGN §15, §16): how many participants a study needs, by simulation.

For each of `studies` simulated studies (independent, seeded), the largest size's worth of
simulated participants run in memory through the study's own visit (`simulate.visit`: the
same games, rounds, ratings and corrective games as `study simulate`, with the study's world,
loop, conditions and balanced blocks; nothing is written: a Ray task may run on another
machine). A study of n participants is the first n of its simulated study, so a balanced
block stays whole and the sizes share their work (100 studies x 24 participants x 3 rounds
is the issue's 7,200 rounds, however many sizes are asked for).

Each size's power, for each pair of conditions and the rounds asked (round 1, the first a
condition acts on, and the last): the share of simulated studies whose report finds the
first condition ahead, that is whose 95% bootstrap interval of the difference of mean exact
win rates (`report_data.difference_interval`, as `study report` computes it) lies above 0;
with its own 95% Wilson interval over the studies, and the mean difference.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from engine.loop.pipeline import RoundOptions
from engine.session.models import Session
from engine.study.participants import balanced_conditions, participant_id
from engine.study.people import PeopleKind, SimulatedParticipant, temperament
from engine.study.report_data import difference_interval
from engine.study.settings import StudySettings

MAX_STUDIES = 10_000
"""Most simulated studies one run may ask for."""
MAX_PARTICIPANTS = 1_000
"""Most participants in one simulated study."""
MIN_PER_ARM = 2
"""Fewest participants an arm needs in a simulated study for its interval to count."""


@dataclass(frozen=True)
class PowerProgress:
    """A simulated participant finished (`done` of `total`)."""

    done: int
    total: int


@dataclass(frozen=True)
class PowerRow:
    """One size, pair of conditions and round: how often the difference was found."""

    participants: int
    first: str
    second: str
    round: int
    found: int
    """Simulated studies whose interval of (first − second) lies above 0."""
    studies: int
    power: float
    low: float
    """The 95% Wilson interval of `power` over the studies."""
    high: float
    mean_difference: float
    """The mean over the studies of mean(first) − mean(second)."""

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict (`study power --json`)."""
        return dict(self.__dict__)


@dataclass(frozen=True)
class PowerResult:
    """Every row, the run's settings and its wall time."""

    rows: tuple[PowerRow, ...]
    studies: int
    sizes: tuple[int, ...]
    people: str
    seed: int
    seconds: float


def wilson_interval(found: int, total: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """The Wilson score interval of a share `found / total` (95% by default).

    Why Wilson: the share is often 0 or 1 with 100 studies, where the normal interval
    collapses to a point; Wilson's stays honest there."""
    if total <= 0:
        raise ValueError("total must be at least 1")
    share = found / total
    denominator = 1 + z * z / total
    centre = (share + z * z / (2 * total)) / denominator
    half = z * math.sqrt(share * (1 - share) / total + z * z / (4 * total * total)) / denominator
    return max(0.0, centre - half), min(1.0, centre + half)


def participant_job(
    settings: StudySettings,
    study: int,
    number: int,
    condition: str,
    people: PeopleKind,
    seed: int,
    progress: Callable[[Any], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> tuple[float, ...]:
    """One simulated participant of simulated study `study`, in memory: the exact win rate of
    the agent after each of their rounds (a job for the pool or a Ray task)."""
    from engine.study.exact_rates import exact_win_rates
    from engine.study.simulate import visit

    rng = np.random.default_rng([seed, study, number])
    simulated = SimulatedParticipant(
        temperament(people, rng), condition, seed=int(rng.integers(2**31))
    )
    session = Session(
        id=participant_id(number),
        name=participant_id(number),
        condition=condition,  # type: ignore[arg-type]
        explainer=settings.explainer,
        world=settings.world,
        loop=settings.loop,
    )
    _, last = visit(
        settings, session, lambda _s: None, simulated, RoundOptions(), None, should_stop
    )
    policies = [np.asarray(r.policy) for r in last.rounds if r.policy is not None]
    won = tuple(exact_win_rates(last.world.to_config(), policies))
    if progress is not None:
        progress(PowerProgress(1, 0))  # one participant done: the driver counts them
    return won


def _jobs(
    settings: StudySettings, studies: int, size: int, people: PeopleKind, seed: int
) -> list[tuple[Any, ...]]:
    """Every simulated participant of every simulated study, in order."""
    jobs = []
    for study in range(studies):
        # Each simulated study draws its own block orders (from the run's seed and its index).
        blocks = int(np.random.SeedSequence([seed, study]).generate_state(1)[0])
        conditions = balanced_conditions(settings.conditions, blocks, 0, size)
        for number, condition in enumerate(conditions, start=1):
            jobs.append((settings, study, number, condition, people, seed))
    return jobs


def power_rows(
    rates: dict[tuple[int, int], tuple[float, ...]],
    conditions: dict[tuple[int, int], str],
    pairs: Sequence[tuple[str, str]],
    sizes: Sequence[int],
    studies: int,
    rounds: Sequence[int],
) -> list[PowerRow]:
    """The table, from each (study, participant)'s exact win rates and condition."""
    rows = []
    for size, (first, second), round_index in itertools.product(sizes, pairs, rounds):
        found, differences = 0, []
        for study in range(studies):
            groups: dict[str, list[float]] = {first: [], second: []}
            for number in range(1, size + 1):
                condition = conditions[(study, number)]
                won = rates[(study, number)]
                if condition in groups and len(won) > round_index:
                    groups[condition].append(won[round_index])
            if min(len(groups[first]), len(groups[second])) < MIN_PER_ARM:
                continue  # one person an arm has no spread: no interval to speak of
            found_here = difference_interval(groups[first], groups[second], seed=study)
            differences.append(found_here.mean)
            found += found_here.low > 0
        counted = len(differences)
        low, high = wilson_interval(found, counted) if counted else (0.0, 1.0)
        rows.append(
            PowerRow(
                size,
                first,
                second,
                round_index,
                found,
                counted,
                found / counted if counted else 0.0,
                low,
                high,
                float(np.mean(differences)) if differences else float("nan"),
            )
        )
    return rows


def condition_pairs(conditions: Sequence[str]) -> list[tuple[str, str]]:
    """explained vs none where both are in the study, else every pair in the study's order."""
    if "explained" in conditions and "none" in conditions:
        return [("explained", "none")]
    return list(itertools.combinations(conditions, 2))


def study_power(
    settings: StudySettings,
    sizes: Sequence[int],
    studies: int,
    *,
    people: PeopleKind = "mixed",
    seed: int = 0,
    workers: int = 2,
    cluster: str = "local",
    address: str | None = None,
    progress: Callable[[PowerProgress], None] | None = None,
) -> PowerResult:
    """Run the simulated studies (see the module's docstring) and tabulate their power."""
    import time

    from engine.loop.cluster import JobFailed, check_cluster, run_jobs

    check_cluster(cluster)
    least = MIN_PER_ARM * len(settings.conditions)
    if not sizes or any(not least <= n <= MAX_PARTICIPANTS for n in sizes):
        raise ValueError(
            f"participants must be from {least} ({MIN_PER_ARM} per condition) to "
            f"{MAX_PARTICIPANTS}, got {list(sizes)}"
        )
    if not 1 <= studies <= MAX_STUDIES:
        raise ValueError(f"studies must be from 1 to {MAX_STUDIES}, got {studies}")
    if len(settings.conditions) < 2:
        raise ValueError("a power analysis compares conditions: the study has only one")
    if settings.max_rounds < 1:
        raise ValueError("a power analysis needs a corrective round: the study's max rounds is 0")
    temperament(people, np.random.default_rng(0))  # refuses an unknown kind at once
    started = time.perf_counter()
    size = max(sizes)
    jobs = _jobs(settings, studies, size, people, seed)
    done = [0]

    def counted(_event: object) -> None:
        done[0] += 1
        if progress is not None:
            progress(PowerProgress(done[0], len(jobs)))

    try:
        results = run_jobs(
            participant_job,
            jobs,
            workers,
            counted,
            cluster=cluster,  # type: ignore[arg-type]
            address=address,
        )
    except JobFailed as failed:
        _, study, number, condition, _, _ = jobs[failed.index]
        raise JobFailed(
            failed.index,
            f"simulated study {study}, participant {number} ({condition}, seed {seed}) "
            f"failed: {failed.reason}",
        ) from None
    rates = {(job[1], job[2]): won for job, won in zip(jobs, results, strict=True)}
    conditions = {(job[1], job[2]): job[3] for job in jobs}
    rounds = sorted({1, settings.max_rounds})
    rows = power_rows(
        rates, conditions, condition_pairs(settings.conditions), sorted(set(sizes)), studies, rounds
    )
    return PowerResult(
        tuple(rows), studies, tuple(sorted(set(sizes))), people, seed, time.perf_counter() - started
    )
