"""Builders of realistic sessions for the session-file tests."""

from __future__ import annotations

from pathlib import Path

import pytest

from engine.attribution.types import FeatureSummary
from engine.demonstrations import Demonstration, Step
from engine.evaluation_result import EvaluationResult
from engine.explanation.types import Check, Explanation, Recommendation
from engine.session import (
    Interview,
    RoundRecord,
    Session,
    SessionStore,
    ShapValues,
    WorldSettings,
)

FEATURES = (
    "distance_to_goal",
    "distance_to_hole",
    "monster_location",
    "distance_to_monster",
    "agent_location",
)


def make_demo(index: int, round: int = 0, steps: int = 6, outcome: str = "goal") -> Demonstration:
    """A demonstration walking down column 0 and back (cells stay inside the 4x4 map).

    Only its cells are checked on load; `outcome` is what the status and the loop read."""
    path = [0, 4, 8, 4] * (steps // 4 + 1)
    made = [
        Step(
            agent=path[t],
            monster=2 + (t % 3),
            intended_action=1,
            executed_action=1 if t % 5 else 2,
            reward=-1.0,
        )
        for t in range(steps)
    ]
    return Demonstration(
        id=f"d{index:03d}",
        round=round,
        steps=made,
        final_agent=path[steps],
        final_monster=2,
        outcome=outcome,
        **{"return": -float(steps)},
        source="naive",
        created_at="2025-01-01T00:00:00+00:00",
    )


def make_round(index: int, ids: list[str], *, ncells: int = 16, done: bool = True) -> RoundRecord:
    """A finished round record with every optional part filled in."""
    summary = [
        FeatureSummary(name=n, mean=-0.1 * k, std=0.2, mean_abs=0.3, direction=0.5, effect="falls")
        for k, n in enumerate(FEATURES)
    ]
    return RoundRecord(
        index=index,
        training_set=ids,
        sampled_ids=ids[:2] if index else [],
        sample_seed=7 if index else None,
        seed=index,
        hyperparameters={"hidden": [32, 32], "lr": 0.01},
        loss_curve=[3.0, 2.5, 2.25],
        state_reward=[0.5] * 80,
        policy=[[(a + m) % 4 for m in range(ncells)] for a in range(ncells)],
        training_seconds=1.5,
        evaluation=EvaluationResult(
            mean_return=10.0,
            win_rate=0.5,
            eaten_rate=0.2,
            hole_rate=0.2,
            timeout_rate=0.1,
            episodes=1000,
        )
        if done
        else None,
        shap=summary if done else None,
        shap_values=ShapValues(
            state_ids=[0, 1],
            cells=[(0, 2), (4, 3)],
            weights=[0.75, 0.25],
            values=[[0.1, 0.2, 0.3, 0.4, 0.5], [0.0, -0.1, 0.2, 0.0, 0.1]],
            base_value=-0.5,
        ),
        explanation=Explanation(
            backend="offline",
            model="offline-rules-1",
            markdown="# Round\nKeep **farther** from the monster.",
            effects={"distance_to_monster": "falls"},
            recommendations=(
                Recommendation(feature="distance_to_monster", change="farther", advice="Wait."),
            ),
            checks=(Check(kind="information", feature="agent_location", message="Small."),),
        )
        if done
        else None,
        stages_done=["trained", "evaluated", "attributed", "explained"] if done else [],
    )


def make_session(
    demos: int = 15, *, rounds: int = 1, steps: int = 6, session_id: str = "alice-abc123"
) -> Session:
    """A session with `demos` round-0 demonstrations and `rounds` finished rounds."""
    demonstrations = [make_demo(i, 0, steps) for i in range(demos)]
    records = []
    for r in range(rounds):
        extra = [make_demo(demos + 5 * (r - 1) + k, r, steps) for k in range(5)] if r else []
        demonstrations += extra
        ids = [d.id for d in (extra or demonstrations[:15])]
        record = make_round(r, ids)
        if r < rounds - 1:
            record.rating, record.choice = 4, "correct"
        records.append(record)
    return Session(
        id=session_id,
        name="Alice's first try",
        created_at="2025-01-01T00:00:00+00:00",
        world=WorldSettings(slip=0.1),
        demonstrations=demonstrations,
        rounds=records,
        interview=None,
    )


def full_session() -> Session:
    """Two rounds, a rating, a choice and an interview: every part of the file used."""
    session = make_session(15, rounds=2)
    session.rounds[-1].rating = 6
    session.interview = Interview(answers={"trust": "Mostly."}, completed_at="2025-01-02")
    return session


@pytest.fixture
def store(tmp_path: Path) -> SessionStore:
    """A store on an empty folder."""
    return SessionStore(tmp_path / "sessions")
