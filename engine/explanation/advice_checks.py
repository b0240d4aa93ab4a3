"""Checks that advice keeps to the round's figures and to itself (DESIGN §8).

Run on the offline explanation and on every LLM reply alike:
- `needless_change`: a recommendation (or a feature called wrong) for an agent at its best,
  which changed demonstrations cannot improve;
- `against_figures`: a claim that the agent ignores the goal, the monster or the holes while
  it never loses that way (never runs out of moves, is never caught, never falls in), or a
  recommendation about a way of losing that happened in no game at all;
- `self_contradiction`: two pieces of advice that pull opposite ways: the same feature both
  closer and farther, or "make every move bring you nearer" beside "go around, even if it
  takes longer".
Plain regular expressions over English, read as `matching_text` gives them, in linear time.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING

from engine.explanation.standing import happened
from engine.explanation.types import Check, Explanation
from engine.text_safety import matching_text

if TYPE_CHECKING:
    from engine.explanation.context import ExplanationContext

_LOSS_OF = {
    "distance_to_goal": ("timeout", "timeout_rate", "it never runs out of moves"),
    "distance_to_hole": ("hole", "hole_rate", "it never falls into a hole"),
    "distance_to_monster": ("eaten", "eaten_rate", "it is never caught by the monster"),
}
"""Each distance feature: the way of losing it is about, its rate, and the fact in words."""

_OBJECT_FEATURE = {
    "goal": "distance_to_goal",
    "monster": "distance_to_monster",
    "wumpus": "distance_to_monster",
    "hole": "distance_to_hole",
    "holes": "distance_to_hole",
}

_IGNORES = re.compile(
    r"\b(?:ignor(?:e|es|ed|ing)|overlook(?:s|ed|ing)?|neglect(?:s|ed|ing)?"
    r"|hardly\s+(?:ever\s+)?(?:takes?|took|pays?\s+(?:any\s+)?attention\s+to|notices?|cares?"
    r"\s+about|looks?\s+at|considers?)"
    r"|pays?\s+(?:no|little)\s+attention\s+to"
    r"|(?:does\s+not|doesn't|did\s+not|didn't|never|not)\s+(?:yet\s+)?(?:take|takes|pay\s+attention"
    r"\s+to|notice|care\s+about|avoid|mind|watch\s+out\s+for|consider|learn(?:ed)?\s+about)"
    r"|is\s+(?:blind|unaware|careless)\s+(?:to|of|about)"
    r"|takes?\s+no\s+(?:notice|account)\s+of)"
    r"\b[^.;:!?\n]{0,30}?\b(goal|monster|wumpus|holes?)\b",
    re.IGNORECASE,
)
_SUBJECT = re.compile(r"\b(?:agent|it|its|model|reward|score)\b", re.IGNORECASE)
_YOU = re.compile(r"\b(?:you|your|yourself)\b", re.IGNORECASE)

_HURRY = re.compile(
    r"\b(?:(?:each|every)\s+(?:move|step)\s+(?:brings?|takes?|gets?|moves?)\s+(?:you|it)\s+"
    r"(?:nearer|closer)|shortest\s+(?:way|path|route)|straight\s+(?:to|for)\s+the\s+goal"
    r"|as\s+(?:fast|quickly|directly)\s+as|(?:never|don't|do\s+not)\s+(?:wait|stop|detour)"
    r"|without\s+(?:waiting|stopping|detours?)|no\s+detours?|hurry)\b",
    re.IGNORECASE,
)
_DETOUR = re.compile(
    r"\b(?:go(?:ing)?\s+around|detours?|(?:even\s+if|though)\s+(?:it|that|they)\s+(?:takes?|"
    r"is|are|means?)\s+(?:longer|more)|longer\s+(?:way|path|route)s?"
    r"|wait(?:ing)?\s+(?:for|until|when|while|or)\b)",
    re.IGNORECASE,
)
_OPPOSITES = {("closer", "farther"), ("more_weight", "less_weight")}


def _clause_before(text: str, start: int) -> str:
    """The words of the same clause before `start` (back to , ; : . ! ? or a line)."""
    head = text[max(0, start - 120) : start]
    cut = max(head.rfind(mark) for mark in ".;:!?\n,(")
    return head[cut + 1 :]


def ignored_objects(text: str) -> list[tuple[str, str]]:
    """(feature, phrase) for every claim in `text` that the agent ignores an object."""
    text = matching_text(text)
    found = []
    for match in _IGNORES.finditer(text):
        before = _clause_before(text, match.start())
        if _YOU.search(before) or not _SUBJECT.search(before):
            continue  # an instruction ("do not ignore the goal"), or not about the agent
        found.append((_OBJECT_FEATURE[match.group(1).lower()], match.group(0)))
    return found


def _pieces(explanation: Explanation) -> list[str]:
    """The pieces of advice: each recommendation, and each bullet of the markdown's "change"
    section (an LLM may advise in prose and leave the structured part short)."""
    pieces = [rec.advice for rec in explanation.recommendations]
    section = re.split(
        r"^#+[^\n]*chang[^\n]*$", explanation.markdown, maxsplit=1, flags=re.M | re.I
    )
    if len(section) == 2:
        body = re.split(r"^#+ ", section[1], maxsplit=1, flags=re.M)[0]
        pieces += [line for line in body.splitlines() if line.strip()]
    # The offline text repeats each recommendation as a bullet: one piece, said twice.
    unique = dict.fromkeys(matching_text(piece).strip().lstrip("-*• ").strip() for piece in pieces)
    return [piece for piece in unique if piece]


def _needless(explanation: Explanation) -> list[Check]:
    checks = [
        Check(
            kind="needless_change",
            feature=rec.feature,
            message=(
                "The agent is already at its best: it wins as often as anyone can on this map. "
                "This advice would change games that cannot make it win more; you can finish."
            ),
        )
        for rec in explanation.recommendations
    ]
    checks += [
        Check(
            kind="needless_change",
            feature=name,
            message=(
                "The text calls this wrong for the task, but the agent is at its best: how its "
                "reward is shaped does not change how it plays. Nothing needs correcting."
            ),
        )
        for name, assessment in explanation.assessments.items()
        if assessment == "wrong"
    ]
    return checks


def _against(explanation: Explanation, context: ExplanationContext) -> list[Check]:
    agent = context.standing.agent
    checks: list[Check] = []
    seen: set[str] = set()
    texts = [explanation.markdown, *(rec.advice for rec in explanation.recommendations)]
    for text in texts:
        for feature, phrase in ignored_objects(text):
            outcome, rate, fact = _LOSS_OF[feature]
            if feature in seen or happened(float(getattr(agent, rate))):
                continue
            seen.add(feature)
            checks.append(
                Check(
                    kind="against_figures",
                    feature=feature,
                    message=(
                        f'The text says the agent ignores something ("{phrase}"), but {fact} '
                        "in its test games. Trust the figures."
                    ),
                )
            )
    for rec in explanation.recommendations:
        if rec.feature not in _LOSS_OF or rec.feature in seen:
            continue
        outcome, rate, fact = _LOSS_OF[rec.feature]
        lost = happened(float(getattr(agent, rate))) or context.training_outcomes.get(outcome, 0)
        if not lost:
            seen.add(rec.feature)
            checks.append(
                Check(
                    kind="against_figures",
                    feature=rec.feature,
                    message=(
                        f"This advice is about a way of losing that did not happen: {fact}, "
                        "and neither did any game it learned from."
                    ),
                )
            )
    return checks


def _self_contradictions(explanation: Explanation) -> list[Check]:
    checks: list[Check] = []
    by_feature: dict[str, set[str]] = {}
    for rec in explanation.recommendations:
        by_feature.setdefault(rec.feature, set()).add(rec.change)
    for feature, changes in by_feature.items():
        if any({a, b} <= changes for a, b in _OPPOSITES):
            checks.append(
                Check(
                    kind="self_contradiction",
                    feature=feature,
                    message=(
                        "The advice asks for opposite changes of the same thing "
                        f"({' and '.join(sorted(changes))}). Follow neither until it is clear."
                    ),
                )
            )
    pieces = _pieces(explanation)
    hurry = [(i, m.group(0)) for i, p in enumerate(pieces) if (m := _HURRY.search(p))]
    detour = [(i, m.group(0)) for i, p in enumerate(pieces) if (m := _DETOUR.search(p))]
    pair = next(((h, d) for h in hurry for d in detour if h[0] != d[0]), None)
    if pair is not None:
        checks.append(
            Check(
                kind="self_contradiction",
                message=(
                    f'Two pieces of advice pull opposite ways ("{pair[0][1]}" and '
                    f'"{pair[1][1]}"). Go around the monster when it is near; head for the '
                    "goal otherwise."
                ),
            )
        )
    return checks


def advice_checks(explanation: Explanation, context: ExplanationContext) -> list[Check]:
    """`needless_change`, `against_figures` and `self_contradiction` checks of `explanation`
    against what `context` says of the round (its standing, its games)."""
    checks: list[Check] = []
    if context.standing.at_best:
        checks += _needless(explanation)
    checks += _against(explanation, context)
    checks += _self_contradictions(explanation)
    return checks
