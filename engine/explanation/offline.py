"""The built-in explainer: a deterministic explanation from the numbers and the task's intent.

It is the default and the fallback for every LLM failure, so it must always work, never
contradict the computed directions (DESIGN §7) and only ever advise playing well.
"""

from __future__ import annotations

from collections.abc import Mapping

from engine.attribution.summary import NegligibleReason, negligible_reason
from engine.attribution.types import Effect, FeatureSummary
from engine.evaluation_result import EvaluationResult
from engine.explanation.base import ShouldStop, raise_if_stopped
from engine.explanation.catalogue import (
    LOCATION_SUBJECT,
    OBJECT_OF,
    FeatureCatalogue,
    feature_catalogue,
    grid_direction,
)
from engine.explanation.context import OUTCOME_WORDS, ExplanationContext
from engine.explanation.offline_words import (
    details_lines,
    results_text,
    share,
    title,
    training_games_text,
)
from engine.explanation.types import Assessment, Backend, Change, Explanation, Recommendation

OFFLINE_MODEL = "offline-rules-1"

_ADVICE: dict[tuple[str, ...], str] = {
    ("distance_to_monster", "farther"): (
        "Keep well away from the monster: wait or go around when it is near, "
        "even if it takes longer."
    ),
    ("distance_to_hole", "farther"): (
        "Stay well clear of the holes: choose paths that do not pass right next to a hole, "
        "even if they are longer, because a slip next to a hole can end the game."
    ),
    ("distance_to_hole", "farther", "no slip"): (
        "Stay clear of the holes: never step into one, and where two ways are as short, "
        "take the one that keeps a cell between you and the holes."
    ),
    ("distance_to_goal", "closer"): (
        "Head for the goal in every game: make each move bring you nearer to it, "
        "unless a hole or the monster is in the way."
    ),
    ("distance_to_goal", "closer", "timeout"): (
        "Show it heading for the goal in every game and finish each one: a wait is for "
        "letting the monster pass, not for standing still."
    ),
}

_WANTED = {
    "distance_to_goal": "it should be drawn toward the goal",
    "distance_to_hole": "it should keep away from the holes",
    "distance_to_monster": "it should keep away from the monster",
}


OUTCOME_ADVICE_RATE = 0.1
"""A share of games lost to the monster (or to holes) at or above which the explainer asks to
keep farther from it, whatever the Shapley direction says: a direction can be right and still
too weak to keep the agent safe, and the evaluation shows it."""

_LOSSES = (
    ("eaten_rate", "distance_to_monster", "farther", "was caught by the monster"),
    ("hole_rate", "distance_to_hole", "farther", "fell into a hole"),
    (
        "timeout_rate",
        "distance_to_goal",
        "closer",
        "ran out of moves (it stood still or walked in circles)",
    ),
)
"""Each way of losing a game: its rate, the feature whose advice addresses it, the change."""

COST_OF_FEATURE = {feature: rate for rate, feature, _, _ in _LOSSES}
"""The evaluation rate (games lost that way) that each distance feature's advice addresses."""


def assess(effect: Effect, intent: Effect | None) -> Assessment:
    """`right`/`wrong` when the feature has an intent and a clear effect, else `unclear`."""
    if intent is None or effect == "negligible":
        return "unclear"
    return "right" if effect == intent else "wrong"


def _change_for(intent: Effect) -> Change:
    """The change that moves a distance feature toward its intent."""
    return "closer" if intent == "falls" else "farther"


_NEGLIGIBLE_READINGS: dict[NegligibleReason, str] = {
    "mixed": (
        "the agent's reward depends on this, but in no clear direction yet: it rises in some "
        "places and falls in others."
    ),
    "unclear": "the games visit too few different values of this to tell which way it works.",
    "weak": "the agent hardly pays attention to this.",
}


def _why_negligible(item: FeatureSummary, total: float) -> NegligibleReason:
    """Why a negligible feature is so (`engine.attribution.summary.negligible_reason`)."""
    return negligible_reason(item.direction, item.mean_abs, total)


def _reading(item: FeatureSummary, intent: Effect | None, total: float) -> str:
    """One bullet of 'what the values say': the effect in words, and whether it is right.

    Plain words only (DESIGN §8): the numbers go to the details part and the chart."""
    head = f"- **{title(item.name)}** ({share(item, total)} of what it pays attention to): "
    if item.effect == "negligible":
        text = _NEGLIGIBLE_READINGS[_why_negligible(item, total)]
        if item.name in _WANTED:
            text += f" That is a gap: {_WANTED[item.name]}."
        return head + text
    if item.name in OBJECT_OF:
        thing = OBJECT_OF[item.name]
        if item.effect == "falls":
            text = f"the agent is drawn toward {thing}: the closer it is, the higher it scores."
        else:
            text = (
                f"the agent is pushed away from {thing}: the farther it is, the higher it scores."
            )
        verdict = assess(item.effect, intent)
        if verdict == "right":
            text += " That is right for the task."
        elif verdict == "wrong":
            text += f" That is wrong for the task: {_WANTED.get(item.name, 'it should not')}."
        return head + text
    subject = "it" if item.name == "agent_location" else LOCATION_SUBJECT.get(item.name, "it")
    where = grid_direction(item.effect)
    text = f"the agent scores higher when {subject} is {where}."
    if item.name in LOCATION_SUBJECT:
        text += (
            " Where someone stands matters only through the goal, the holes and the monster, "
            "so this is neither right nor wrong on its own."
        )
    return head + text


def _advice(feature: str, change: Change, slip: float, *, loss: str | None = None) -> str | None:
    """The advice for one change, in words that fit the world (no slips when slip is 0) and,
    where a loss has its own wording (running out of moves), the loss."""
    if loss is not None and (feature, change, loss) in _ADVICE:
        return _ADVICE[(feature, change, loss)]
    if slip <= 0 and (feature, change, "no slip") in _ADVICE:
        return _ADVICE[(feature, change, "no slip")]
    return _ADVICE.get((feature, change))


def _shares(training_outcomes: Mapping[str, int] | None) -> dict[str, float]:
    """Share of the training games that ended each way (empty when not known)."""
    counts = dict(training_outcomes or {})
    total = sum(counts.values())
    return {outcome: n / total for outcome, n in counts.items()} if total else {}


def _cost(
    rec: Recommendation, evaluation: EvaluationResult | None, shares: Mapping[str, float]
) -> float:
    """The share of games lost in the way this recommendation addresses: the agent's test
    games or the games it learned from, whichever lost more (0 if it addresses no loss)."""
    rate = COST_OF_FEATURE.get(rec.feature)
    if rate is None:
        return 0.0
    agent = 0.0 if evaluation is None else float(getattr(evaluation, rate))
    return max(agent, shares.get(rate.removesuffix("_rate"), 0.0))


def offline_recommendations(
    summary: tuple[FeatureSummary, ...],
    catalogue: FeatureCatalogue,
    evaluation: EvaluationResult | None = None,
    *,
    slip: float,
    training_outcomes: Mapping[str, int] | None = None,
) -> tuple[Recommendation, ...]:
    """The changes to ask for: every feature whose effect is wrong, every one ignored, and
    every way games are still lost often (`OUTCOME_ADVICE_RATE`): caught, fell in, or ran
    out of moves, in the agent's test games or in the games it learned from (those are
    drawn again into later rounds); ordered by the share of games each costs, most first
    (DESIGN §8).

    Only features with an intent get one, always toward the intent, so the advice is never
    harmful (never `closer` to a hole or the monster). `slip` picks the advice's wording.
    """
    total = sum(item.mean_abs for item in summary)
    shares = _shares(training_outcomes)
    wrong: list[FeatureSummary] = []
    ignored: list[FeatureSummary] = []
    for item in summary:
        intent = catalogue.intent_of(item.name)
        if intent is None:
            continue
        if item.effect == "negligible":
            ignored.append(item)
        elif item.effect != intent:
            wrong.append(item)
    ordered = sorted(wrong, key=lambda i: -i.mean_abs) + sorted(ignored, key=lambda i: -i.mean_abs)
    out: dict[str, Recommendation] = {}
    for item in ordered:
        change = _change_for(catalogue.intent_of(item.name))  # type: ignore[arg-type]
        advice = _advice(item.name, change, slip)
        if advice is None:
            thing = OBJECT_OF.get(item.name, item.name.replace("_", " "))
            advice = f"Stay {change} to {thing} in your games."
        if item.effect == "negligible":
            thing = OBJECT_OF.get(item.name, item.name.replace("_", " "))
            why = (
                f"its reward changes with {thing}, but in no clear direction yet"
                if _why_negligible(item, total) == "mixed"
                else f"it hardly takes {thing} into account yet"
            )
            advice = f"{advice} (The agent needs this: {why}.)"
        out[item.name] = Recommendation(feature=item.name, change=change, advice=advice)
    names = {item.name for item in summary}
    for rate_name, feature, change, what in _LOSSES if evaluation is not None else ():
        loss = rate_name.removesuffix("_rate")
        rate, share = float(getattr(evaluation, rate_name)), shares.get(loss, 0.0)
        if max(rate, share) < OUTCOME_ADVICE_RATE or feature not in names:
            continue
        if rate >= OUTCOME_ADVICE_RATE:
            why = f"The agent {what} in {rate:.0%} of its games."
        else:
            n = (training_outcomes or {}).get(loss, 0)
            why = (
                f"{n} of the games it learned from {OUTCOME_WORDS[loss]}, and it learns "
                "from those too."
            )
        advice = f"{why} {_advice(feature, change, slip, loss=loss)}"  # type: ignore[arg-type]
        out[feature] = Recommendation(feature=feature, change=change, advice=advice)  # type: ignore[arg-type]
    return tuple(sorted(out.values(), key=lambda rec: -_cost(rec, evaluation, shares)))


def offline_explanation(context: ExplanationContext) -> Explanation:
    """The deterministic explanation of `context` (see the module docstring), checks attached."""
    from engine.explanation.checks import check_explanation

    catalogue = feature_catalogue()
    summary = context.summary
    total = sum(item.mean_abs for item in summary)
    meaning = [f"- **{title(item.name)}**: {catalogue.description(item.name)}" for item in summary]
    by_importance = sorted(summary, key=lambda item: -item.mean_abs)
    readings = [_reading(item, catalogue.intent_of(item.name), total) for item in by_importance]
    recommendations = offline_recommendations(
        summary,
        catalogue,
        context.evaluation,
        slip=context.world.slip,
        training_outcomes=context.training_outcomes,
    )
    if recommendations:
        changes = [f"- {rec.advice}" for rec in recommendations]
    else:
        changes = ["- Nothing needs to change: keep playing the way you do."]
    if context.stalled_games:
        names = ", ".join(context.stalled_games)
        changes.append(
            f"- {names[0].upper()}{names[1:]} ran out of moves: a game left standing teaches "
            "the agent to stand still. If you did not mean it, leave it out of learning "
            "(g, the list of your games)."
        )
    changes.append(
        "- Always play each game as well as you can: the agent learns from everything you "
        "show it, mistakes included. A game that went wrong by accident can be left out "
        "of learning."
    )
    games = training_games_text(context)
    markdown = "\n".join(
        [
            "## What each feature means",
            "",
            *meaning,
            "",
            "## What the values say about the model",
            "",
            "From your games the agent learned what scores well. Most important first:",
            "",
            *readings,
            "",
            results_text(context.evaluation, context.previous),
            *(["", games] if games else []),
            "",
            "## What to change in the demonstrations",
            "",
            *changes,
            "",
            *details_lines(summary, total),
        ]
    )
    explanation = Explanation(
        backend="offline",
        model=OFFLINE_MODEL,
        markdown=markdown,
        effects={item.name: item.effect for item in summary},
        assessments={
            item.name: assess(item.effect, catalogue.intent_of(item.name)) for item in summary
        },
        recommendations=recommendations,
        importance=tuple(item.name for item in by_importance),
    )
    return explanation.model_copy(update={"checks": check_explanation(explanation, summary)})


class OfflineExplainer:
    """The built-in explainer (`offline`): deterministic, instant, needs no network."""

    @property
    def backend(self) -> Backend:
        """Always `offline`."""
        return "offline"

    @property
    def model(self) -> str:
        """The rule set's name and version."""
        return OFFLINE_MODEL

    def explain(
        self, context: ExplanationContext, *, should_stop: ShouldStop | None = None
    ) -> Explanation:
        """Explain the round from its numbers; raises `Cancelled` only if asked to stop."""
        raise_if_stopped(should_stop)
        return offline_explanation(context)
