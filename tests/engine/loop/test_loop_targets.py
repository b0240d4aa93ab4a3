"""The loop's targets (DESIGN §13, issue 11), measured as the experiment measures them.

Seeds 0-9, naive first demonstrations, 5 corrective + 10 sampled per round, every saved
policy evaluated exactly, conditions `explained` and `none` paired by seed (180 rounds, about
a minute on two cores). The figures are printed so a failing run says what it measured.
"""

from __future__ import annotations

import statistics
from collections.abc import Mapping, Sequence
from typing import Any

import pytest
from float_tolerance import float_differences

from engine.loop.experiment import ExperimentResult, ExperimentSettings, run_experiment
from engine.loop.intervals import cell_values, paired_difference

OPTIMUM = {0.0: 1.00, 0.1: 0.7945, 0.2: 0.6040}
"""Exact win rates of the optimal demonstrator (DESIGN §13)."""

SEEDS = tuple(range(10))

PAPER_SEED_0 = {
    (0.0, 0): ("0x1.6ccccccccccbep-1", "0x1.a76666666664dp+4"),
    (0.0, 1): ("0x1.58cccccccccbfp-1", "0x1.8a06666666654p+4"),
    (0.0, 2): ("0x1.2cccccccccccep-1", "0x1.42e6666666668p+4"),
    (0.1, 0): ("0x1.c925728a8ba3ep-2", "0x1.92efc90d4854ep+3"),
    (0.1, 1): ("0x1.109bf684ca46bp-1", "0x1.0e11706b4c6b2p+4"),
    (0.1, 2): ("0x1.e55309ecbbeacp-2", "0x1.ab1a8f789efb9p+3"),
    (0.2, 0): ("0x1.7e49c8aadf051p-2", "0x1.1a7b299fa7a82p+3"),
    (0.2, 1): ("0x1.aed78d929b540p-2", "0x1.5e6bb0b7761aep+3"),
    (0.2, 2): ("0x1.30339368a3de4p-1", "0x1.23d2e0e74426fp+4"),
}
"""Win rate and mean return of the first version's learner (commit 5d8f7dd, `explained`,
seed 0, exact evaluation), stored bit for bit: `learner: paper` must keep reproducing them
(to 1e-9 relative, see `float_tolerance`)."""


@pytest.fixture(scope="module")
def results() -> dict[str, ExperimentResult]:
    """Both conditions over seeds 0-9, with their sessions (the explanations are checked)."""
    return {
        condition: run_experiment(
            ExperimentSettings(seeds=SEEDS, rounds=2, condition=condition, exact_evaluation=True)
        )
        for condition in ("explained", "none")
    }


@pytest.fixture(scope="module")
def rows(results: dict[str, ExperimentResult]) -> list[dict[str, Any]]:
    """Every row of both conditions over seeds 0-9."""
    return [row for result in results.values() for row in result.rows]


NEW_CHECKS = {"needless_change", "against_figures", "self_contradiction"}
"""The checks of advice against the figures and itself (DESIGN §8), which the offline
explainer must never trigger."""


def test_the_offline_advice_never_goes_against_the_figures_or_itself(
    results: dict[str, ExperimentResult],
) -> None:
    """Over the loop's 10 seeds x 3 slips x 3 rounds the offline explanation triggers none of
    the new checks (nor any other); an agent at its best is told so first, gets no
    recommendation and has no feature called wrong; one below it hears the gap in games.
    The explanations are the ones the loop stored: nothing is trained again for this test."""
    from engine.loop.explanation_context import explanation_context

    sessions = results["explained"].sessions
    assert len(sessions) == len(SEEDS) * len(OPTIMUM)
    at_best = below = 0
    for session in sessions:
        for record in session.rounds:
            explanation = record.explanation
            assert explanation is not None and explanation.backend == "offline"
            kinds = {check.kind for check in explanation.checks}
            where = f"{session.id} round {record.index}: {explanation.checks}"
            assert not kinds & NEW_CHECKS, where
            assert not kinds, where
            context = explanation_context(session, record.index)
            standing = context.standing
            assert explanation.markdown.startswith(standing.sentence()), where
            if standing.at_best:
                at_best += 1
                assert explanation.recommendations == (), where
                assert "wins as often as anyone can on this map" in explanation.markdown
                assert "wrong for the task" not in explanation.markdown, where
                assert "wrong" not in explanation.assessments.values(), where
            else:
                below += 1
                assert f"the best possible here is about {round(100 * standing.best)}" in (
                    explanation.markdown
                ), where
    print(f"rounds at their best: {at_best}, below: {below}")
    assert at_best and below  # both kinds of round were seen


def test_a_person_told_the_agent_is_at_its_best_finishes(
    results: dict[str, ExperimentResult],
) -> None:
    """The loop's rounds at their best (round 1 at slip 0 in most seeds, after the monster
    advice of round 0) get no recommendation and the at-best sentence, and the simulated
    person, as the text suggests, finishes: no more rounds are trained, and the later rows
    report the agent they finished with."""
    from engine.loop.explanation_context import round_standing

    explained = results["explained"]
    slip0 = [s for s in explained.sessions if s.world.slip == 0.0]
    assert sum(round_standing(s, 1).at_best for s in slip0 if len(s.rounds) > 1) >= 3  # type: ignore[union-attr]
    for session in explained.sessions:
        last = session.rounds[-1]
        standing = round_standing(session, last.index)
        assert standing is not None
        if len(session.rounds) < 3:  # finished early: its last round was at its best
            assert standing.at_best and last.choice == "finish"
            assert last.explanation is not None and last.explanation.recommendations == ()
        assert all(not round_standing(session, r.index).at_best for r in session.rounds[:-1])  # type: ignore[union-attr]
        rows = [
            row
            for row in explained.rows
            if row["slip"] == session.world.slip and row["seed"] == session.loop.seed
        ]
        assert [row["round"] for row in rows] == [0, 1, 2]
        for row in rows[len(session.rounds) :]:
            assert row["win_rate"] == last.evaluation.win_rate and row["train_seconds"] == 0.0  # type: ignore[union-attr]
    assert any(len(s.rounds) < 3 for s in explained.sessions)
    assert all(len(s.rounds) == 3 for s in results["none"].sessions)


def _means(rows: Sequence[Mapping[str, Any]], condition: str) -> dict[tuple[float, int], float]:
    cells = cell_values(rows, "win_rate", condition=condition)
    return {cell: statistics.fmean(by_seed.values()) for cell, by_seed in cells.items()}


def _shown(rows: Sequence[Mapping[str, Any]]) -> str:
    lines = []
    for condition in ("explained", "none"):
        means = _means(rows, condition)
        for slip in OPTIMUM:
            figures = " / ".join(f"{means[(slip, r)]:.3f}" for r in range(3))
            lines.append(f"{condition} slip {slip:g} rounds 0/1/2: {figures}")
    for cell, found in paired_difference(rows, "explained", "none").items():
        lines.append(f"explained - none slip {cell[0]:g} round {cell[1]}: {found}")
    return "\n".join(lines)


def test_explained_nears_the_optimum(rows: list[dict[str, Any]]) -> None:
    """By round 2 ≥ 0.95 / 0.90 / 0.85 × the optimum at slip 0 / 0.1 / 0.2; round 1 ≥ 0.85 ×."""
    print(_shown(rows))
    means = _means(rows, "explained")
    for slip, share in ((0.0, 0.95), (0.1, 0.90), (0.2, 0.85)):
        assert means[(slip, 2)] >= share * OPTIMUM[slip], _shown(rows)
        assert means[(slip, 1)] >= 0.85 * OPTIMUM[slip], _shown(rows)


def test_the_explanations_help(rows: list[dict[str, Any]]) -> None:
    """`explained` beats `none` after each corrective round at every slip level.

    Round 1: by 0.15 on average (0.18 / 0.14 / 0.13), every paired 95% bootstrap interval
    above 0. Round 2: by 0.08 on average (0.03 / 0.12 / 0.10), the intervals above 0 at slip
    0.1 and 0.2 ([0.00, 0.07] at slip 0). DESIGN §13 asks 0.15 by round 2: not met, because
    the people learner gets `none` itself to 0.97 at slip 0 by round 2 (it learns from the
    naive games that won), which leaves at most 0.03 there. Weighting corrections more
    (recency 6 or 10) gives 0.11-0.12 and makes a simulated person's own corrections
    unstable (test_loop_people.py then fails): the product keeps the people-safe weights."""
    difference = paired_difference(rows, "explained", "none")
    for slip in OPTIMUM:
        assert difference[(slip, 1)].low > 0, _shown(rows)
        assert difference[(slip, 2)].mean > 0, _shown(rows)
    for slip in (0.1, 0.2):
        assert difference[(slip, 2)].low > 0, _shown(rows)
    first = statistics.fmean(difference[(slip, 1)].mean for slip in OPTIMUM)
    second = statistics.fmean(difference[(slip, 2)].mean for slip in OPTIMUM)
    assert first >= 0.14, _shown(rows)
    assert second >= 0.07, _shown(rows)


def test_no_explainer_could_widen_the_round2_margin_to_the_target(
    rows: list[dict[str, Any]],
) -> None:
    """Why the round-2 margin of DESIGN §13 (0.15) is out of reach for this learner: even an
    `explained` condition at the optimum at every slip would beat today's `none` by less.

    The ceiling is the mean over the slip levels of (optimum − `none`'s round-2 win rate):
    (1.00 − 0.97) + (0.79 − 0.68) + (0.60 − 0.45), over 3, about 0.10. A tripwire, not a
    target: if `none` ever learns less from the naive games, this fails, and the margin
    assertion above should then be raised to what DESIGN asks."""
    none = _means(rows, "none")
    ceiling = statistics.fmean(OPTIMUM[slip] - none[(slip, 2)] for slip in OPTIMUM)
    print(f"round-2 margin ceiling: {ceiling:.3f}")
    assert ceiling < 0.15, _shown(rows)


def test_round_zero_is_the_same_in_both_conditions(rows: list[dict[str, Any]]) -> None:
    """The pairing is real: both conditions start from the same naive games and learner."""
    difference = paired_difference(rows, "explained", "none")
    assert all(difference[(slip, 0)].mean == 0 for slip in OPTIMUM)


def test_the_paper_learner_reproduces_the_first_version() -> None:
    result = run_experiment(
        ExperimentSettings(seeds=(0,), rounds=2, exact_evaluation=True, learner="paper")
    )
    found = {
        (row["slip"], row["round"]): (row["win_rate"], row["mean_return"]) for row in result.rows
    }
    expected = {
        key: (float.fromhex(win), float.fromhex(mean)) for key, (win, mean) in PAPER_SEED_0.items()
    }
    # The first version's figures to 1e-9 relative, not to the last bit: float sums differ in
    # their last bit between CPUs and library builds (a researcher's machine is not ours).
    differences = float_differences(
        {str(k): list(v) for k, v in found.items()}, {str(k): list(v) for k, v in expected.items()}
    )
    assert not differences, differences
    assert all(row["learner"] == "paper" for row in result.rows)
    session = result.sessions[0]
    assert all(set(r.training_weights.values()) == {1.0} for r in session.rounds)
