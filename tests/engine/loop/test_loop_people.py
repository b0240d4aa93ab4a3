"""Learning holds for human-like play (DESIGN §13, last paragraph; issue 11).

Simulated people (`engine.simulated_people`) wait while the monster passes, press 10-15%
wrong keys, play some games carelessly, and leave one game standing until its 100 steps run
out. On their games, through the real round pipeline and its weights, the learned agent must
win at least the person's own share of won games, at least half the optimum, never time out
in more than 10% of games, and not hang on the learner's seed.
"""

from __future__ import annotations

import numpy as np
import pytest

from engine.irl import learn_reward
from engine.loop.pipeline import RoundOptions, run_round
from engine.loop.weights import demonstration_weights
from engine.planning import exact_evaluation, optimal_policy
from engine.session.models import LoopSettings, Session, WorldSettings
from engine.simulated_people import CAREFUL_PERSON, Person, simulate_people
from engine.world.config import WorldConfig

PERSON = Person(wrong_key_rate=0.12, careless_share=0.3, hesitation=0.5, stalled_games=1)
"""The hand-played session of issue 11, simulated: 15 games with one 100-step stall."""


def _session(slip: float, seed: int, learner: str = "people") -> Session:
    session = Session(
        id=f"person-{seed}",
        name="a simulated person",
        condition="none",
        world=WorldSettings(slip=slip),
        loop=LoopSettings(seed=seed, learner=learner),  # type: ignore[arg-type]
    )
    session = session.changed(
        demonstrations=simulate_people(session.world.to_config(), 15, seed, person=PERSON)
    )
    return session


def test_the_simulated_person_plays_like_one() -> None:
    games = simulate_people(WorldConfig(), 15, 0, person=PERSON)
    outcomes = [g.outcome for g in games]
    assert outcomes[0] == "timeout" and games[0].length == 100  # the stalled game
    assert {"goal", "eaten", "hole"} <= set(outcomes)
    waits = sum(
        before[0] == after[0]
        for game in games[1:]
        for before, after in zip(game.states(), game.states()[1:], strict=False)
    )
    assert waits > 0  # walked into the edge while the monster passed
    again = simulate_people(WorldConfig(), 15, 0, person=PERSON)
    assert again == games  # deterministic for the seed


@pytest.mark.parametrize("slip", [0.0, 0.1, 0.2])
def test_a_persons_rounds_learn_what_the_person_shows(slip: float) -> None:
    """Round 0 on the person's 15 games, then two rounds of 5 careful games (which still
    hesitate and misclick): every round, over 5 sessions."""
    config = WorldConfig(slip=slip)
    optimum = exact_evaluation(config, optimal_policy(config)).win_rate
    problems = []
    for seed in range(5):
        session = _session(slip, seed)
        for index in range(3):
            if index:
                session = session.with_round_changes(-1, choice="correct")
                new = simulate_people(
                    config,
                    5,
                    100 * seed + index,
                    person=CAREFUL_PERSON,
                    round=index,
                    first_index=len(session.demonstrations),
                )
                session = session.changed(demonstrations=[*session.demonstrations, *new])
            options = RoundOptions(exact_evaluation=True, explain_hidden=False)
            session = run_round(session, save=lambda _s: None, options=options)
            record = session.rounds[-1]
            share = np.mean(
                [session.demonstration(i).outcome == "goal" for i in record.training_set]
            )
            result = record.evaluation
            assert result is not None
            line = (
                f"seed {seed} round {index}: agent {result.win_rate:.2f} (timeouts "
                f"{result.timeout_rate:.2f}), the person's games {share:.2f}, optimum {optimum:.2f}"
            )
            print(line)
            if not (
                result.win_rate >= share
                and result.win_rate >= 0.5 * optimum
                and result.timeout_rate <= 0.10
            ):
                problems.append(line)
    assert not problems, problems


@pytest.mark.parametrize("slip", [0.0, 0.1, 0.2])
def test_the_result_does_not_hang_on_the_learners_seed(slip: float) -> None:
    """Issue 11 measured 0.00-0.50 over learner seeds on one hand-played set; here five
    learner seeds on each of four people's sets stay within 0.15 of each other."""
    config = WorldConfig(slip=slip)
    for seed in range(4):
        games = simulate_people(config, 15, seed, person=PERSON)
        weights = demonstration_weights(games, round_index=0)
        rates = [
            exact_evaluation(
                config,
                learn_reward(
                    config, games, seed=learner_seed, weights=[weights[g.id] for g in games]
                ).policy,
            ).win_rate
            for learner_seed in range(5)
        ]
        print(f"slip {slip} set {seed}: {np.round(rates, 3)}")
        assert max(rates) - min(rates) <= 0.15, rates
