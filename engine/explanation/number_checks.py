"""Rates the prose claims, checked against the round's figures.

An LLM may write "the agent now wins 90% of its games" of a round it won 20% of; the effect
checks never read the prose, so such a claim went to the user unchecked. Every rate a sentence
claims is read: a percentage ("90%", "ninety-nine percent"), a share ("nine games out of ten",
"9 in 10", "3/4", "half"), a rate written as a fraction ("the win rate is 0.99") and an
absolute word ("never caught" is 0%, "always wins" 100%). Each is tied to the outcome named
nearest before it (won, eaten, hole, ran out of moves; after it when none comes before) and
compared with that rate of the round and of the earlier rounds (a text may say "up from 40%");
a claim that matches none of them within `TOLERANCE_POINTS` is a `contradiction`.

Not read as claims: sentences about the person's own games (the prompt gives their shares
too), differences ("12 points more", "fewer than the best"), what could be ("the best it
could do is 85%") and advice ("never step next to a hole"). One pass of compiled patterns
over the text: linear, whatever the sentence's length.
"""

from __future__ import annotations

import bisect
import re
from collections.abc import Sequence
from dataclasses import dataclass

from engine.evaluation_result import EvaluationResult
from engine.explanation.types import Check
from engine.text_safety import matching_text

TOLERANCE_POINTS = 5.0
"""A claimed rate within this many percentage points of a figure agrees with it."""

_OUTCOMES = {
    "win_rate": (
        r"win|wins|won|winning|victor(?:y|ies)|reach(?:es|ed|ing)?\s+the\s+goal"
        r"|gets?\s+to\s+the\s+goal|succeed\w*|success\w*",
        "wins",
    ),
    "eaten_rate": (r"eaten|caught|catch(?:es)?|eats|eating", "is eaten in"),
    "hole_rate": (r"holes?|falls?|fell|falling", "falls into a hole in"),
    "timeout_rate": (
        r"time[sd]?\s*out|timeouts?|ran\s+out|runs?\s+out|running\s+out|stalls?|stalled",
        "runs out of moves in",
    ),
}
_OUTCOME = re.compile(
    "|".join(rf"(?P<{key}>\b(?:{pattern})\b)" for key, (pattern, _) in _OUTCOMES.items())
)

_UNITS = [
    "zero",
    "one",
    "two",
    "three",
    "four",
    "five",
    "six",
    "seven",
    "eight",
    "nine",
    "ten",
    "eleven",
    "twelve",
    "thirteen",
    "fourteen",
    "fifteen",
    "sixteen",
    "seventeen",
    "eighteen",
    "nineteen",
]
_TENS = ["twenty", "thirty", "forty", "fifty", "sixty", "seventy", "eighty", "ninety"]
_NUMBER_WORD = re.compile(
    rf"\b(?:(?P<tens>{'|'.join(_TENS)})(?:[- ](?P<unit>{'|'.join(_UNITS[1:10])}))?"
    rf"|(?P<small>{'|'.join(_UNITS)})|(?P<hundred>(?:a|one)\s+hundred))\b"
)
"""Numbers written in words, zero to one hundred ("ninety-nine", "a hundred")."""

_NUMBER = r"\d+(?:\.\d+)?"
_RATE = re.compile(
    rf"(?P<percent>(?<![\d.])(?P<p>{_NUMBER})\s?(?:%|percent\b|per\s+cent\b))"
    rf"|(?P<ratio>(?<![\d.])(?P<n>{_NUMBER})\s+(?:[a-z]+\s+){{0,3}}?"
    rf"(?:out\s+of|in|of\s+every|in\s+every)\s+(?P<m>\d+)\b)"
    rf"|(?P<slash>(?<![\d./])(?P<sn>\d+)\s*/\s*(?P<sm>\d+)(?![\d/]))"
    rf"|(?P<fraction>\b(?:rate|probability|chance|share|fraction)\s+(?:is|was|of|at|=|:)?\s*"
    rf"(?:now\s+|only\s+|about\s+|around\s+|roughly\s+)?(?P<f>0?\.\d+|1\.0+|0|1)(?![\d%]|\.\d))"
    r"|(?P<share>\b(?P<sw>half|a\s+third|two\s+thirds|a\s+quarter|three\s+quarters)\b)"
)
"""A claimed rate: a percentage, N out of (in) M, N/M, a rate given as a fraction, a share."""

_SHARES = {"half": 50.0, "athird": 100 / 3, "twothirds": 200 / 3, "aquarter": 25.0}
_SHARES["threequarters"] = 75.0

_ABSOLUTE = re.compile(
    r"(?<!not\s)(?<!n't\s)\b(?P<word>never|always)\b(?:\s+(?:once|again|been|gets?|got|is|was|"
    r"be|even|really|actually))*\s+(?=\S)"
    r"|\b(?P<every>every|each|all(?:\s+of)?)\s+(?:(?:its|the|his|her|their|of|those|these)\s+)?"
    r"(?:test\s+)?(?:games?|episodes?|times?|tries|runs?)\b"
)
"""An absolute word: never (0%) or always (100%) just before an outcome; every, each or all
of its games next to one (100%)."""

_NOT_A_CLAIM = re.compile(
    r"\b(?:you|your|yours|demonstrat\w*|training|people|person|best|optimal|optimum|could|"
    r"would|might|possible|possibly|should|must|need|needs|target|aim|expect\w*|hope|if|"
    r"make\s+sure|so\s+that|importance|direction|shapley)\b"
)
"""Sentences about the person's games, what could be, or advice: not claims of the round."""

_DIFFERENCE = re.compile(
    r"\s*(?:of\s+the\s+time\s+|of\s+(?:its\s+)?games\s+)?(?:\w+\s+)?"
    r"(?:more|fewer|less|higher|lower|better|worse|points?|above|below|short|than|behind|"
    r"percentage\s+points?)\b"
)
"""What follows a number that makes it a difference ("10% more", "12 points below")."""

_SENTENCE_END = re.compile(r"[.!?]+(?=\s|$)|\n")
_LIST_MARK = re.compile(r"^\s*(?:[-*+>#]+|\d+[.)])\s*")


@dataclass(frozen=True)
class Claim:
    """A rate the text claims: which outcome, how much (percent), and how it was written."""

    outcome: str
    percent: float
    words: str


def _numbers_as_digits(sentence: str) -> str:
    """The sentence with numbers written in words as digits ("ninety-nine" -> "99")."""

    def digits(match: re.Match[str]) -> str:
        if match["hundred"]:
            return "100"
        if match["small"]:
            return str(_UNITS.index(match["small"]))
        value = 10 * (_TENS.index(match["tens"]) + 2)
        return str(value + (_UNITS.index(match["unit"]) if match["unit"] else 0))

    return _NUMBER_WORD.sub(digits, sentence)


def _rate_of(match: re.Match[str]) -> float | None:
    """The percentage a `_RATE` match claims, or None when it claims none."""
    if match["percent"]:
        return float(match["p"])
    if match["ratio"] or match["slash"]:
        n, m = (match["n"], match["m"]) if match["ratio"] else (match["sn"], match["sm"])
        whole = float(m)
        return None if whole <= 0 or float(n) > whole else 100.0 * float(n) / whole
    if match["fraction"]:
        value = float(match["f"])
        return 100.0 * value if value <= 1 else None
    return _SHARES[re.sub(r"\s+", "", match["sw"])]


class _Outcomes:
    """The outcomes a sentence names, found by position in logarithmic time (a sentence may
    be a whole reply long: no step may scan them all)."""

    def __init__(self, text: str) -> None:
        found = [
            (m.start(), m.end(), next(k for k, v in m.groupdict().items() if v))
            for m in _OUTCOME.finditer(text)
        ]
        self.found = found
        self.starts = [start for start, _, _ in found]
        self.ends = [end for _, end, _ in found]

    def nearest(self, start: int, end: int) -> str | None:
        """The outcome named nearest before [start, end), else the nearest after it."""
        before = bisect.bisect_right(self.ends, start)
        if before:
            return self.found[before - 1][2]
        after = bisect.bisect_left(self.starts, end)
        return self.found[after][2] if after < len(self.found) else None

    def starting_at(self, position: int) -> tuple[int, int, str] | None:
        """The outcome named right at `position`, if one is."""
        i = bisect.bisect_left(self.starts, position)
        return self.found[i] if i < len(self.found) and self.starts[i] == position else None

    def ending_before(self, position: int, within: int) -> tuple[int, int, str] | None:
        """The last outcome named ending at most `within` characters before `position`."""
        i = bisect.bisect_right(self.ends, position)
        if i and position - self.ends[i - 1] <= within:
            return self.found[i - 1]
        return None


def claims_in(sentence: str) -> list[Claim]:
    """Every rate one sentence claims about the round's agent (`matching_text` applied)."""
    text = _LIST_MARK.sub("", _numbers_as_digits(sentence.lower()))
    if _NOT_A_CLAIM.search(text):
        return []
    outcomes = _Outcomes(text)
    if not outcomes.found:
        return []
    claims: list[Claim] = []
    taken: list[int] = []  # where the numeric claims end, in order
    for match in _RATE.finditer(text):
        percent = _rate_of(match)
        if percent is None or _DIFFERENCE.match(text, match.end()):
            continue
        outcome = outcomes.nearest(match.start(), match.end())
        if outcome is not None:
            claims.append(Claim(outcome, percent, match.group().strip()))
            taken.append(match.end())
    for match in _ABSOLUTE.finditer(text):
        if match["word"]:  # "never caught": the outcome follows at once
            following = outcomes.starting_at(match.end())
            if following and match.start() > 0:  # a sentence opening on it is advice
                percent = 0.0 if match["word"] == "never" else 100.0
                claims.append(Claim(following[2], percent, text[match.start() : following[1]]))
            continue
        near = outcomes.ending_before(match.start(), 12)  # "wins every game"
        if near is None:
            continue
        i = bisect.bisect_left(taken, near[0])
        if i < len(taken) and taken[i] <= match.start():
            continue  # "wins 60% of every game": the number is the claim
        claims.append(Claim(near[2], 100.0, text[near[0] : match.end()]))
    return claims


def number_checks(markdown: str, figures: Sequence[EvaluationResult]) -> list[Check]:
    """A `contradiction` per claimed rate that matches no figure (linear time)."""
    if not figures:
        return []
    checks: list[Check] = []
    seen: set[tuple[str, float]] = set()
    for sentence in _SENTENCE_END.split(matching_text(markdown)):
        for claim in claims_in(sentence):
            known = [100.0 * getattr(figure, claim.outcome) for figure in figures]
            key = (claim.outcome, round(claim.percent, 1))
            if claim.percent > 100 or key in seen:
                continue
            if any(abs(claim.percent - value) <= TOLERANCE_POINTS for value in known):
                continue
            seen.add(key)
            verb = _OUTCOMES[claim.outcome][1]
            words = claim.words if len(claim.words) <= 60 else claim.words[:57] + "..."
            checks.append(
                Check(
                    kind="contradiction",
                    message=(
                        f'The text says "{words}": that the agent {verb} {claim.percent:.0f}% '
                        f"of its games, but this round it {verb} {known[0]:.0f}%. Trust the "
                        "numbers."
                    ),
                )
            )
    return checks
