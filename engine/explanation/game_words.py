"""The games a piece of advice is about, named as the person knows them (DESIGN §8).

A person who sees "game 4" in the header, the games list and the export must read the same
number in the explanation, with the round they played it in, and be told when a game of an
earlier round was drawn again into this one ("game 4, from your first 15, was used again"):
otherwise advice about round-0 games reads as if it were about the games just played.
"""

from __future__ import annotations

from collections.abc import Sequence

from engine.explanation.context import TrainingGame

_SINGULAR = {
    "goal": "reached the goal",
    "hole": "fell into a hole",
    "eaten": "was caught by the monster",
    "timeout": "ran out of moves",
}
_PLURAL = {**_SINGULAR, "eaten": "were caught by the monster"}


def names(labels: Sequence[str]) -> str:
    """`game 3`, `game 3 and game 7`, `game 3, game 7 and game 9`."""
    labels = list(labels)
    if len(labels) <= 1:
        return "".join(labels)
    return f"{', '.join(labels[:-1])} and {labels[-1]}"


def capitalised(text: str) -> str:
    """The text with its first letter upper-case (a list of games that opens a sentence)."""
    return text[:1].upper() + text[1:]


def outcome_verb(outcome: str, count: int) -> str:
    """How `count` games ended, with the verb agreeing ("was caught", "were caught")."""
    return (_SINGULAR if count == 1 else _PLURAL)[outcome]


def round_words(round_index: int, first_round_games: int | None) -> str:
    """Where a game came from: "from your first 15" (round 0), "from round 2"."""
    if round_index == 0:
        return f"from your first {first_round_games}" if first_round_games else "from round 0"
    return f"from round {round_index}"


def drawn_again_words(games: Sequence[TrainingGame], first_round_games: int | None) -> str:
    """Which of `games` were drawn again from earlier rounds, by round ("" if none):
    "game 4, from your first 15, was used again"."""
    by_round: dict[int, list[str]] = {}
    for game in games:
        if game.drawn_again:
            by_round.setdefault(game.round, []).append(game.label)
    parts = []
    for index in sorted(by_round):
        labels = by_round[index]
        verb = "was" if len(labels) == 1 else "were"
        parts.append(f"{names(labels)}, {round_words(index, first_round_games)}, {verb} used again")
    return "; ".join(parts)


def lost_games_sentence(
    games: Sequence[TrainingGame], outcome: str, first_round_games: int | None
) -> str:
    """The training games that ended with `outcome`, named, with where they came from:
    "Of the games it learned from, game 2 and game 17 were caught by the monster (game 2,
    from your first 15, was used again)." ("" when there are none)."""
    lost = [game for game in games if game.outcome == outcome]
    if not lost:
        return ""
    text = (
        f"Of the games it learned from, {names([g.label for g in lost])} "
        f"{outcome_verb(outcome, len(lost))}"
    )
    again = drawn_again_words(lost, first_round_games)
    return f"{text} ({again})." if again else f"{text}."
