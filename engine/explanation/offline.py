"""The built-in explainer: a deterministic explanation from the numbers and the task's intent.

It is the default and the fallback for every LLM failure, so it must always work, never
contradict the computed directions (DESIGN §7) or the round's figures, and only ever advise
playing well. It says first where the agent stands against the best this map allows; what to
advise is decided in `offline_advice`, the sentences that only report in `offline_words`.
"""

from __future__ import annotations

from engine.attribution.summary import NegligibleReason, negligible_reason
from engine.attribution.types import Effect, FeatureSummary
from engine.explanation.base import ShouldStop, raise_if_stopped
from engine.explanation.catalogue import (
    LOCATION_SUBJECT,
    OBJECT_OF,
    feature_catalogue,
    grid_direction,
)
from engine.explanation.context import ExplanationContext
from engine.explanation.effect_words import effect_label, verdict
from engine.explanation.offline_advice import (
    LOSS_OF_FEATURE,
    OUTCOME_ADVICE_RATE,
    agent_rate,
    offline_recommendations,
)
from engine.explanation.offline_words import (
    details_lines,
    results_text,
    share,
    title,
    training_games_text,
)
from engine.explanation.standing import happened
from engine.explanation.types import Assessment, Backend, Explanation, Recommendation

__all__ = ["OFFLINE_MODEL", "OUTCOME_ADVICE_RATE", "OfflineExplainer", "offline_explanation"]

OFFLINE_MODEL = "offline-rules-1"

_WANTED = {
    "distance_to_goal": "it should be drawn toward the goal",
    "distance_to_hole": "it should keep away from the holes",
    "distance_to_monster": "it should keep away from the monster",
}

_NEVER = {
    "distance_to_goal": "it never runs out of moves",
    "distance_to_hole": "it never falls into a hole",
    "distance_to_monster": "it is never caught by the monster",
}
"""Said of a feature whose way of losing never happens: its reading then costs no games."""


def assess(effect: Effect, intent: Effect | None) -> Assessment:
    """`right`/`wrong` when the feature has an intent and a clear effect, else `unclear`."""
    if intent is None or effect == "negligible":
        return "unclear"
    return "right" if effect == intent else "wrong"


_NEGLIGIBLE_READINGS: dict[NegligibleReason, str] = {
    "mixed": (
        "the agent's reward depends on this, but in no clear direction yet: it rises in some "
        "places and falls in others."
    ),
    "unclear": "the games visit too few different values of this to tell which way it works.",
    "weak": "the agent hardly pays attention to this.",
}


def _costs_games(name: str, context: ExplanationContext) -> bool:
    """The way of losing this distance feature is about happens in the agent's games."""
    loss = LOSS_OF_FEATURE.get(name)
    return loss is not None and happened(agent_rate(context, loss))


def _reading(item: FeatureSummary, context: ExplanationContext, total: float) -> str:
    """One bullet of 'what the values say': the effect in the one vocabulary (the chart's
    words), what it means, and whether it is right; at its best, no verdict at all.

    Plain words only (DESIGN §8): the numbers go to the details part and the chart."""
    at_best = context.standing.at_best
    head = (
        f"- **{title(item.name)}** ({share(item, total)} of what it pays attention to), "
        f"*{effect_label(item, total)}* — "
    )
    if item.effect == "negligible":
        text = _NEGLIGIBLE_READINGS[negligible_reason(item.direction, item.mean_abs, total)]
        if item.name in _WANTED and not at_best:
            if _costs_games(item.name, context):
                text += f" That is a gap: {_WANTED[item.name]}."
            else:
                text += f" It costs no games: {_NEVER[item.name]}."
        return head + text
    if item.name in OBJECT_OF:
        thing = OBJECT_OF[item.name]
        if item.effect == "falls":
            text = f"the agent is drawn toward {thing}: the closer it is, the higher it scores."
        else:
            text = (
                f"the agent is pushed away from {thing}: the farther it is, the higher it scores."
            )
        found = verdict(item, at_best=at_best)
        if found == "right":
            text += " That is right for the task."
        elif found == "wrong" and _costs_games(item.name, context):
            text += f" That is wrong for the task: {_WANTED.get(item.name, 'it should not')}."
        elif found == "wrong":
            text += (
                f" That would be wrong for the task, but it costs no games: {_NEVER[item.name]}."
            )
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


AT_BEST_READING = (
    "The agent plays as well as it can, so how its reward is shaped does not change how it "
    "plays: none of this needs correcting."
)


def _changes(context: ExplanationContext, recommendations: tuple[Recommendation, ...]) -> list[str]:
    """The bullets of "What to change": the advice, a stalled game, the standing rule."""
    if context.standing.at_best:
        return [
            "- Nothing needs to change: the agent is at its best. You can finish now (f), or "
            "watch it play first (w)."
        ]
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
    return changes


def offline_explanation(context: ExplanationContext) -> Explanation:
    """The deterministic explanation of `context` (see the module docstring), checks attached."""
    from engine.explanation.checks import check_explanation

    catalogue = feature_catalogue()
    summary = context.summary
    standing = context.standing
    total = sum(item.mean_abs for item in summary)
    meaning = [f"- **{title(item.name)}**: {catalogue.description(item.name)}" for item in summary]
    by_importance = sorted(summary, key=lambda item: -item.mean_abs)
    readings = [_reading(item, context, total) for item in by_importance]
    if standing.at_best:
        readings.append(f"\n{AT_BEST_READING}")
    recommendations = offline_recommendations(context, catalogue)
    changes = _changes(context, recommendations)
    games = training_games_text(context)
    markdown = "\n".join(
        [
            standing.sentence(),
            "",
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
            *details_lines(summary, total, standing),
        ]
    )
    explanation = Explanation(
        backend="offline",
        model=OFFLINE_MODEL,
        markdown=markdown,
        effects={item.name: item.effect for item in summary},
        assessments={
            item.name: "unclear"
            if standing.at_best
            else assess(item.effect, catalogue.intent_of(item.name))
            for item in summary
        },
        recommendations=recommendations,
        importance=tuple(item.name for item in by_importance),
    )
    checks = check_explanation(explanation, summary, context=context)
    return explanation.model_copy(update={"checks": checks})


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
