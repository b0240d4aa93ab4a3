"""Issue 25, the claimed-rate check: 8 of 10 false claims got through on a round that won 60%.

Two percentages in one sentence, "nine games out of ten", "never caught", "win rate is 0.99",
"ninety-nine percent", a sentence over 400 characters: every number of every sentence is now
read, in digits or words, as a percentage, a share or a fraction, and never/always/every are
claims too. True statements, advice and the person's own figures stay unflagged.
"""

from __future__ import annotations

import pytest

from engine.evaluation_result import EvaluationResult
from engine.explanation.number_checks import number_checks

NOW = EvaluationResult(
    mean_return=1.0, win_rate=0.6, eaten_rate=0.2, hole_rate=0.15, timeout_rate=0.05, episodes=1000
)
BEFORE = EvaluationResult(
    mean_return=-3.0, win_rate=0.4, eaten_rate=0.3, hole_rate=0.2, timeout_rate=0.1, episodes=1000
)
LONG = (
    "Looking at the results in detail, and "
    + "considering the many aspects of the learned behaviour, " * 8
    + "the agent wins 90% of its games"
)

FALSE = [
    "The agent wins 95% of its games and is eaten in only 2% of them.",
    "It wins 60% of its games and falls into a hole in 40% of them.",
    "The agent reaches the goal nine games out of ten.",
    "The agent is never caught by the monster.",
    "Its win rate is 0.99.",
    "It wins ninety-nine percent of the time.",
    "It always wins.",
    "The agent wins every game it plays.",
    "The agent wins 9 in 10 games now.",
    "It falls into a hole half the time.",
    LONG + ".",
]
TRUE = [
    "In 1000 test games the agent won 60% of the time, was eaten by the monster in 20%, fell "
    "into a hole in 15% and ran out of moves in 5% (average points per game: 1.0).",
    "The win rate is up from 40% last round.",
    "It wins 61.5% of its games, up from 40%.",
    "It wins six games out of ten, and is caught in one game out of five.",
    "Its win rate is 0.6.",
    "It no longer falls into holes as often: 15% now.",
    "It does not always win.",
    "In every possible game the agent won 60% of the time.",
    "It wins 20% more games than last round.",
]
NOT_CLAIMS = [
    "Never step next to a hole.",
    "Always head for the goal.",
    "Your games reached the goal 90% of the time.",
    "The best it could do is win 85% of its games.",
    "- Distance to the nearest hole: importance 20%, direction +0.35, read as rises",
    "Keep away from the monster so that it never catches the agent.",
]


@pytest.mark.parametrize("text", FALSE)
def test_a_false_claim_is_a_contradiction(text: str) -> None:
    assert len(LONG) > 400
    checks = number_checks(text, (NOW, BEFORE))
    assert checks and all(c.kind == "contradiction" for c in checks), text
    assert "Trust the numbers" in checks[0].message


@pytest.mark.parametrize("text", TRUE + NOT_CLAIMS)
def test_true_statements_and_advice_are_not_flagged(text: str) -> None:
    assert number_checks(text, (NOW, BEFORE)) == [], text


def test_the_check_names_what_the_text_said_and_the_round_did() -> None:
    (check,) = number_checks("The agent is never caught by the monster.", (NOW,))
    assert check.message.startswith('The text says "never caught"')
    assert "is eaten in 0% of its games, but this round it is eaten in 20%" in check.message


def test_every_claim_of_a_long_text_is_read_in_linear_time() -> None:
    # No timing asserted (benchmarks/ measures); a quadratic path would not finish.
    text = ("The agent wins 95% of its games, nine games out of ten " + "x" * 40 + " ") * 5_000
    assert number_checks(text, (NOW,))
