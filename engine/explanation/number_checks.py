"""Rates the prose claims, checked against the round's figures (issue 12).

An LLM may write "the agent now wins 90% of its games" of a round it won 20% of; the effect
checks never read the prose, so such a claim went to the user unchecked. A sentence that
names exactly one outcome (won, eaten, hole, ran out of moves) and gives one percentage is
compared with that rate of the round and of the earlier rounds (a text may say "up from 40%");
a claim that matches none of them within `TOLERANCE_POINTS` is a `contradiction`. Sentences
about the person's own games are skipped: the prompt also gives their shares.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

from engine.evaluation_result import EvaluationResult
from engine.explanation.types import Check
from engine.text_safety import matching_text

TOLERANCE_POINTS = 5.0
"""A claimed rate within this many percentage points of a figure agrees with it."""

MAX_SENTENCE = 400
"""Longer "sentences" (no full stop for 400 characters) are not read: not prose."""

_OUTCOMES = {
    "win_rate": (
        re.compile(r"\b(?:win|wins|won|winning|reach(?:es|ed)?\s+the\s+goal|succeed\w*)\b", re.I),
        "wins",
    ),
    "eaten_rate": (re.compile(r"\b(?:eaten|caught|catches|eats)\b", re.I), "is eaten in"),
    "hole_rate": (re.compile(r"\b(?:holes?|falls?|fell)\b", re.I), "falls into a hole in"),
    "timeout_rate": (
        re.compile(r"\b(?:time[sd]?\s*out|timeouts?|ran\s+out|runs?\s+out|stalls?)\b", re.I),
        "runs out of moves in",
    ),
}
_PERCENT = re.compile(r"(?<![\d.])(\d{1,3}(?:\.\d{1,2})?)\s?(?:%|percent\b|per\s+cent\b)", re.I)
_ABOUT_PERSON = re.compile(r"\b(?:you|your|yours|demonstrat\w*|training|people|person)\b", re.I)
_SENTENCE_END = re.compile(r"[.!?]+(?:\s|$)|\n")


def number_checks(markdown: str, figures: Sequence[EvaluationResult]) -> list[Check]:
    """A `contradiction` per sentence whose one claimed rate matches no figure (linear time)."""
    if not figures:
        return []
    checks: list[Check] = []
    text = matching_text(markdown)
    for sentence in _SENTENCE_END.split(text):
        if len(sentence) > MAX_SENTENCE or ("%" not in sentence and "cent" not in sentence):
            continue
        claims = _PERCENT.findall(sentence)
        named = [key for key, (pattern, _) in _OUTCOMES.items() if pattern.search(sentence)]
        if len(claims) != 1 or len(named) != 1 or _ABOUT_PERSON.search(sentence):
            continue
        claimed = float(claims[0])
        key = named[0]
        known = [100.0 * getattr(figure, key) for figure in figures]
        if claimed > 100 or any(abs(claimed - value) <= TOLERANCE_POINTS for value in known):
            continue
        checks.append(
            Check(
                kind="contradiction",
                message=(
                    f"The text says the agent {_OUTCOMES[key][1]} {claimed:g}% of its games, "
                    f"but this round it {_OUTCOMES[key][1]} {known[0]:.0f}%. Trust the numbers."
                ),
            )
        )
    return checks
