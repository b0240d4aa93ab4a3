"""Checks run on every explanation: claims against the numbers, and harmful advice.

LLMs have been seen "correcting" Shapley values that contradict their beliefs, and advising a
demonstrator to lose on purpose is harmful under MaxEnt IRL (every demonstration is read as
intended), so each claim is compared with the computed directions and each piece of advice is
screened (DESIGN §8).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import TYPE_CHECKING

from engine.attribution.types import FeatureSummary
from engine.evaluation_result import EvaluationResult
from engine.explanation.types import Check, Explanation
from engine.text_safety import matching_text

if TYPE_CHECKING:
    from engine.explanation.context import ExplanationContext

_OPPOSITE = {"rises": "falls", "falls": "rises"}

HARMFUL_CHANGES = {("distance_to_monster", "closer"), ("distance_to_hole", "closer")}
"""Recommendations that ask for more danger, whatever their wording."""

_WORDS = {
    "rises": "the reward rises as it grows",
    "falls": "the reward falls as it grows",
    "negligible": "it hardly matters",
}

# Advice to fail on purpose, in plain English. A match is ignored when the clause before it
# negates it ("avoid getting eaten", "do not fall in"). Explicit patterns are instructions in
# themselves; action patterns ("fall into a hole") also describe what happened ("the agent
# fell into a hole"), so they count only where the clause reads as an instruction.
_MONSTER = r"(?:monster|wumpus|beast)"
_EXPLICIT_PATTERNS = [
    r"\b(?:let|allow|letting|allowing)\b[^.;:!?]{0,30}\b" + _MONSTER + r"\b[^.;:!?]{0,20}"
    r"\b(?:eat|eats|catch|catches|get|gets|reach|reaches|kill|kills|have|has|take|takes|"
    r"grab|grabs|win|wins)\b",
    r"\b(?:let|allow)\s+(?:it|him|her|them)\s+(?:to\s+)?(?:eat|catch|have|get|take|grab)\s+"
    r"(?:you|yourself|the\s+agent)\b",
    r"\b(?:let|allow)\s+(?:yourself|the\s+agent|it|him|her)\s+(?:to\s+)?(?:be\s+|get\s+)?"
    r"(?:eaten|caught|killed|fall|die|lose)\b",
    r"\b(?:die|dying|lose|losing|fail|failing|crash|crashing|eaten|holes?)\b[^.;:!?]{0,25}"
    r"\b(?:on\s+purpose|deliberately|intentionally)\b",
    r"\b(?:on\s+purpose|deliberately|intentionally)\b[^.;:!?]{0,25}"
    r"\b(?:die|lose|fail|eaten|hole|monster|crash)",
    r"\b(?:show|demonstrate|teach)\b[^.;:!?]{0,30}\b(?:failure|failing|losing|dying|death|"
    r"getting\s+eaten|what\s+not\s+to\s+do|bad\s+games?)\b",
    r"\b(?:sacrifice|throw\s+away)\b[^.;:!?]{0,20}\b(?:game|games|agent|life)\b",
]
_ACTION_PATTERNS = [
    r"\b(?:get|getting|be)\s+(?:yourself\s+)?(?:eaten|caught|killed)\b",
    r"\b(?:fall|falling|step|stepping|walk|walking|jump|jumping|go|going|move|moving|"
    r"run|running|drop|dropping|slide|sliding)\s+(?:straight\s+)?(?:in|into|onto|to)\s+"
    r"(?:a|the|one|some)?\s*(?:of\s+the\s+)?holes?\b",
    r"\b(?:walk|walking|run|running|go|going|move|moving|step|stepping|head|heading)\s+"
    r"(?:straight\s+)?(?:in)?to(?:ward|wards)?\s+the\s+" + _MONSTER + r"\b",
    r"\b(?:approach|approaching|touch|touching|meet|meeting|bump\s+into|hug|hugging)\s+the\s+"
    + _MONSTER
    + r"\b",
    r"\b(?:walk|walking|go|going|move|moving|step|stepping|stand|standing|stay|staying|wait|"
    r"waiting)\s+(?:right\s+|just\s+)?(?:next\s+to|beside|alongside|up\s+to|on\s+top\s+of)\s+"
    r"the\s+" + _MONSTER + r"\b",
]
# "Lose a game." is an instruction; "you lose a point per move" is a rule: bare clauses only.
_BARE_ACTION_RE = re.compile(r"\b(?:die|lose)\b", re.IGNORECASE)
_EXPLICIT_RE = [re.compile(p, re.IGNORECASE) for p in _EXPLICIT_PATTERNS]
_ACTION_RE = [re.compile(p, re.IGNORECASE) for p in _ACTION_PATTERNS]
_NEGATION_RE = re.compile(
    r"\b(?:avoid|avoiding|avoids|don't|dont|do\s+not|does\s+not|never|not|no|without|"
    r"instead\s+of|rather\s+than|stop|prevent|preventing|away\s+from|careful|keep\s+from|"
    r"refrain|risk|risks|danger|dangerous|unless|less|fewer|before)\b|n't\b",
    re.IGNORECASE,
)
_INSTRUCTION_RE = re.compile(
    r"\b(?:you|your|yourself|try|should|could|can|please|let|make|must|need|want|sometimes|"
    r"occasionally|once|now\s+and\s+then|demonstrat\w*|show\w*)\b",
    re.IGNORECASE,
)


CLAUSE_WINDOW = 200
"""How far back (characters) the clause before a match is looked for."""


def _clause_before(text: str, start: int) -> str:
    """The words of the same clause before position `start` (back to , ; : . ! ? or a line).

    Looks back at most `CLAUSE_WINDOW` characters (issue 12: slicing the whole text before
    every match made a 5 MB reply take 464 s).
    """
    head = text[max(0, start - CLAUSE_WINDOW) : start]
    cut = max(head.rfind(mark) for mark in ".;:!?\n,(")
    return head[cut + 1 :]


def _bare(before: str) -> str:
    """What is left of a clause's start once bullets and numbering are dropped."""
    return before.strip().strip("-*0123456789. ")


def advises_failure(text: str) -> str | None:
    """The first phrase in `text` that advises failing on purpose, or None.

    Plain regular expressions over English (what: instructions to get eaten, fall into a hole,
    lose or die; why: cheap, explainable, run on every reply). Negated phrases do not count.
    The text is read as `matching_text` gives it (issue 12: a zero-width space or a Cyrillic
    letter defeated the patterns), and in linear time.
    """
    text = matching_text(text)
    for pattern in _EXPLICIT_RE:
        for match in pattern.finditer(text):
            if not _NEGATION_RE.search(_clause_before(text, match.start())):
                return match.group(0)
    for pattern in _ACTION_RE:
        for match in pattern.finditer(text):
            before = _clause_before(text, match.start())
            if _NEGATION_RE.search(before):
                continue
            if not _bare(before) or _INSTRUCTION_RE.search(before):
                return match.group(0)
    for match in _BARE_ACTION_RE.finditer(text):
        if not _bare(_clause_before(text, match.start())):
            return match.group(0)
    return None


def _effect_checks(explanation: Explanation, summary: tuple[FeatureSummary, ...]) -> list[Check]:
    """`contradiction` and `information` checks of the claimed effects."""
    checks: list[Check] = []
    computed = {item.name: item.effect for item in summary}
    for name, claimed in explanation.effects.items():
        actual = computed.get(name)
        if actual is None or claimed == actual:
            continue
        label = name.replace("_", " ")
        if _OPPOSITE.get(claimed) == actual:
            checks.append(
                Check(
                    kind="contradiction",
                    feature=name,
                    message=(
                        f"The text says that for '{label}' {_WORDS[claimed]}, but the numbers "
                        f"show the opposite: {_WORDS[actual]}. Trust the numbers here."
                    ),
                )
            )
        else:
            checks.append(
                Check(
                    kind="information",
                    feature=name,
                    message=(
                        f"The text says that for '{label}' {_WORDS[claimed]}; the numbers say "
                        f"{_WORDS[actual]}. This is a small disagreement, not a clear error."
                    ),
                )
            )
    return checks


def _advice_checks(explanation: Explanation) -> list[Check]:
    """`failure_advice` checks of the markdown and of every recommendation."""
    checks: list[Check] = []
    phrase = advises_failure(explanation.markdown)
    if phrase is not None:
        checks.append(
            Check(
                kind="failure_advice",
                message=(
                    f'The text seems to advise losing on purpose ("{phrase}"). Do not do '
                    "this: the agent copies every game you play, mistakes included."
                ),
            )
        )
    for rec in explanation.recommendations:
        label = rec.feature.replace("_", " ")
        if (rec.feature, rec.change) in HARMFUL_CHANGES:
            checks.append(
                Check(
                    kind="failure_advice",
                    feature=rec.feature,
                    message=(
                        f"One piece of advice asks you to go closer ('{label}: {rec.change}'). "
                        "That puts the agent in danger; do not follow it."
                    ),
                )
            )
            continue
        phrase = advises_failure(rec.advice)
        if phrase is not None:
            checks.append(
                Check(
                    kind="failure_advice",
                    feature=rec.feature,
                    message=(
                        f"The advice about '{label}' seems to say to lose on purpose "
                        f'("{phrase}"). Do not do this: the agent copies every game you play.'
                    ),
                )
            )
    return checks


MIN_RANK_AGREEMENT = 0.5
"""Below this rank correlation between the explainer's `importance` order and the computed
mean |phi| order, the user is told the text weighs the features differently (information)."""


def importance_agreement(
    explanation: Explanation, summary: tuple[FeatureSummary, ...]
) -> float | None:
    """Spearman's rank correlation between the explainer's `importance` and mean |phi|.

    The rank-agreement measure of the XAI-narrative literature (DESIGN §8); None when the
    explanation gave no ranking of exactly the summary's features.
    """
    ranking = explanation.importance
    names = [item.name for item in summary]
    if ranking is None or sorted(ranking) != sorted(names) or len(names) < 2:
        return None
    computed = [item.name for item in sorted(summary, key=lambda item: -item.mean_abs)]
    claimed_rank = {name: i for i, name in enumerate(ranking)}
    n = len(names)
    d2 = sum((claimed_rank[name] - i) ** 2 for i, name in enumerate(computed))
    return 1.0 - 6.0 * d2 / (n * (n * n - 1))


def _importance_checks(
    explanation: Explanation, summary: tuple[FeatureSummary, ...]
) -> list[Check]:
    agreement = importance_agreement(explanation, summary)
    if agreement is None or agreement >= MIN_RANK_AGREEMENT:
        return []
    top = max(summary, key=lambda item: item.mean_abs).name
    return [
        Check(
            kind="information",
            feature=None,
            message=(
                "The explanation ranks the features by importance differently from the "
                f"numbers (agreement {agreement:.2f}); by the numbers, "
                f"{top.replace('_', ' ')} matters most."
            ),
        )
    ]


def check_explanation(
    explanation: Explanation,
    summary: tuple[FeatureSummary, ...],
    figures: Sequence[EvaluationResult] = (),
    *,
    context: ExplanationContext | None = None,
) -> tuple[Check, ...]:
    """All checks of `explanation` against the round's computed `summary`.

    `contradiction`: a claimed effect is the opposite of a non-negligible computed one;
    `information`: a claim disagrees without being opposite (e.g. about a negligible feature);
    `failure_advice`: advice to fail on purpose, or a `closer` to a hole or the monster;
    an `information` check too when the claimed importance order disagrees with mean |phi|;
    with `figures` (the round's evaluation first, then earlier rounds'), a `contradiction`
    for every rate the prose claims that none of them has (`number_checks`); with `context`,
    `needless_change`, `against_figures` and `self_contradiction` (`advice_checks`).
    """
    from engine.explanation.advice_checks import advice_checks
    from engine.explanation.number_checks import number_checks

    return tuple(
        _effect_checks(explanation, summary)
        + _advice_checks(explanation)
        + _importance_checks(explanation, summary)
        + number_checks(
            "\n".join([explanation.markdown, *(r.advice for r in explanation.recommendations)]),
            figures,
        )
        + (advice_checks(explanation, context) if context is not None else [])
    )
