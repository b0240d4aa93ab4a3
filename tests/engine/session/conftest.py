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
    TrainingSettings,
    WorldSettings,
)

FEATURES = (
    "distance_to_goal",
    "distance_to_hole",
    "monster_location",
    "distance_to_monster",
    "agent_location",
)


MONSTER_CYCLE = (2, 6, 10, 9, 8, 9, 10, 6)
"""The monster walking its track on the 4x4 map (cells 2, 6, 10, 9, 8) and back, one
adjacent cell a step, as `engine.world` moves it."""
PATH_TO_GOAL = ((1, 4), (1, 8), (2, 9), (1, 13), (2, 14), (2, 15))
"""(action, cell reached) of the 6-step way from S (0) to G (15) between the holes."""


def _caught(agent: list[int], monster: list[int]) -> bool:
    """The monster meets the agent: the same cell, or the agent steps onto the monster's cell
    (caught before the monster moves on; a file with such a game is refused on load)."""
    if any(a == m for a, m in zip(agent, monster, strict=True)):
        return True
    return any(agent[t + 1] == monster[t] for t in range(len(agent) - 1))


def make_demo(index: int, round: int = 0, steps: int = 6, outcome: str = "goal") -> Demonstration:
    """A game that could have been played on the 4x4 map (issue 13: the old one put the
    monster off its track): the person waits at S (walks into the top edge; every fifth wait
    the ice turns a press left into up, still into the edge) for `steps - 6` steps, then takes
    the 6-step way to G while the monster walks its track without meeting them.

    `outcome` is what the status and the loop read ('goal' is what the moves reach; other
    outcomes end the same moves short of G: 'timeout' for a game that used all its steps)."""
    from engine.model import TabularModel
    from engine.world import WorldConfig

    if steps < len(PATH_TO_GOAL):
        raise ValueError(f"a game to the goal takes at least {len(PATH_TO_GOAL)} steps")
    waits = steps - len(PATH_TO_GOAL)
    actions = [(0, 3) if t % 5 == 4 else (3, 3) for t in range(waits)]
    actions += [(a, a) for a, _ in PATH_TO_GOAL]
    agent = [0] * (waits + 1) + [cell for _, cell in PATH_TO_GOAL]
    phase = next(
        k
        for k in range(len(MONSTER_CYCLE))
        if not _caught(
            agent, [MONSTER_CYCLE[(k + t) % len(MONSTER_CYCLE)] for t in range(steps + 1)]
        )
    )
    monster = [MONSTER_CYCLE[(phase + t) % len(MONSTER_CYCLE)] for t in range(steps + 1)]
    monster[-1] = monster[-2]  # the game ends at G before the monster moves
    model = TabularModel.from_config(WorldConfig())
    made = [
        Step(
            agent=agent[t],
            monster=monster[t],
            intended_action=intended,
            executed_action=executed,
            reward=float(model.entry_reward[model.state_index(agent[t + 1], monster[t + 1])]),
        )
        for t, (intended, executed) in enumerate(actions)
    ]
    return Demonstration(
        id=f"d{index:03d}",
        round=round,
        steps=made,
        final_agent=agent[-1],
        final_monster=monster[-1],
        outcome=outcome,
        **{"return": float(sum(step.reward for step in made))},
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
        hyperparameters=TrainingSettings(hidden_size=32, learning_rate=0.01),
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
            record = record.model_copy(update={"rating": 4, "choice": "correct"})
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
    session = session.with_round_changes(-1, rating=6)
    session = session.changed(
        interview=Interview(answers={"trust": "Mostly."}, completed_at="2025-01-02")
    )
    return session


@pytest.fixture
def store(tmp_path: Path) -> SessionStore:
    """A store on an empty folder."""
    return SessionStore(tmp_path / "sessions")
