"""What the offline explainer advises (DESIGN §8, "Advice a person can act on").

Advice is given only for losses that happened (in the agent's test games or in the games it
learned from), ordered by the games they cost, and each piece names the training games it is
about with their rounds. An agent at its best gets none: changed demonstrations cannot make it
win more. Every recommendation moves a distance feature toward the task's intent, so the
advice is never harmful (never `closer` to a hole or the monster), and no two pieces pull
opposite ways (no "make every move count" beside "go around, even if it takes longer").
"""

from __future__ import annotations

from dataclasses import dataclass

from engine.attribution.summary import negligible_reason
from engine.attribution.types import FeatureSummary
from engine.explanation.catalogue import OBJECT_OF, FeatureCatalogue
from engine.explanation.context import OUTCOME_WORDS, ExplanationContext
from engine.explanation.game_words import lost_games_sentence
from engine.explanation.map_advice import hole_advice
from engine.explanation.standing import happened, of_100
from engine.explanation.types import Change, Recommendation

OUTCOME_ADVICE_RATE = 0.1
"""A share of games lost to the monster (or to holes, or out of moves) at or above which the
explainer asks for the change whatever the Shapley direction says: a direction can be right
and still too weak to keep the agent safe, and the evaluation shows it."""


@dataclass(frozen=True)
class Loss:
    """One way of losing a game and the advice that addresses it."""

    outcome: str
    rate: str
    feature: str
    change: Change
    agent_words: str


LOSSES = (
    Loss("eaten", "eaten_rate", "distance_to_monster", "farther", "was caught by the monster"),
    Loss("hole", "hole_rate", "distance_to_hole", "farther", "fell into a hole"),
    Loss(
        "timeout",
        "timeout_rate",
        "distance_to_goal",
        "closer",
        "ran out of moves (it stood still or walked in circles)",
    ),
)
"""Each way of losing: its outcome, its rate, the feature whose advice addresses it, the change."""

LOSS_OF_FEATURE = {loss.feature: loss for loss in LOSSES}
"""The way of losing each distance feature's advice addresses."""

MONSTER_ADVICE = (
    "Keep well away from the monster: wait or go around when it is near, even if it takes longer."
)
TIMEOUT_ADVICE = (
    "Show it heading for the goal in every game and finish each one: a wait is for letting "
    "the monster pass, not for standing still."
)


def _advice_words(loss: Loss, context: ExplanationContext) -> str:
    """The advice for one way of losing, worded for this world's map and ice."""
    if loss.outcome == "eaten":
        return MONSTER_ADVICE
    if loss.outcome == "hole":
        return hole_advice(context.world)
    return TIMEOUT_ADVICE


def training_count(context: ExplanationContext, outcome: str) -> int:
    """How many of the round's training games ended with `outcome`."""
    return int(context.training_outcomes.get(outcome, 0))


def training_share(context: ExplanationContext, outcome: str) -> float:
    """The share of the round's training games that ended with `outcome` (0 if not known)."""
    total = sum(context.training_outcomes.values())
    return training_count(context, outcome) / total if total else 0.0


def agent_rate(context: ExplanationContext, loss: Loss) -> float:
    """How often the agent loses this way (its exact evaluation where known)."""
    return float(getattr(context.standing.agent, loss.rate))


def loss_happened(context: ExplanationContext, loss: Loss) -> bool:
    """The agent lost this way in its test games, or a game it learned from did."""
    return happened(agent_rate(context, loss)) or training_count(context, loss.outcome) > 0


def cost(context: ExplanationContext, loss: Loss) -> float:
    """The share of games this way of losing costs: the agent's or its teacher's, the larger."""
    return max(agent_rate(context, loss), training_share(context, loss.outcome))


def _needs_it(item: FeatureSummary, catalogue: FeatureCatalogue) -> bool:
    """The feature's effect is not the task's intent (wrong or ignored)."""
    return item.effect != catalogue.intent_of(item.name)


def _why(context: ExplanationContext, loss: Loss) -> str:
    """Why this advice: the agent's games lost this way, then the training games, named."""
    parts = []
    rate = agent_rate(context, loss)
    if happened(rate):
        parts.append(f"The agent {loss.agent_words} in {of_100(rate)} of 100 games.")
    if context.training_games:
        named = lost_games_sentence(context.training_games, loss.outcome, context.first_round_games)
        if named:
            parts.append(named[:-1] + ", and it learns from those too.")
    elif training_count(context, loss.outcome):
        n = training_count(context, loss.outcome)
        parts.append(
            f"{n} of the games it learned from {OUTCOME_WORDS[loss.outcome]}, and it learns "
            "from those too."
        )
    return " ".join(parts)


def _direction_note(item: FeatureSummary, total: float, context: ExplanationContext) -> str:
    """What the reward lacks, said only where the agent's own games show the loss."""
    loss = LOSS_OF_FEATURE[item.name]
    if not happened(agent_rate(context, loss)):
        return ""
    thing = OBJECT_OF[item.name]
    if item.effect == "negligible":
        if negligible_reason(item.direction, item.mean_abs, total) == "mixed":
            return f" (The agent needs this: its reward changes with {thing}, but in no clear way.)"
        return f" (The agent needs this: it hardly takes {thing} into account yet.)"
    return ""


def offline_recommendations(
    context: ExplanationContext, catalogue: FeatureCatalogue
) -> tuple[Recommendation, ...]:
    """The changes to ask for, most costly first; none for an agent at its best.

    A feature gets one when its way of losing happened and either its effect is not the
    task's intent (wrong or ignored) or that loss costs at least `OUTCOME_ADVICE_RATE` of the
    games (the agent's or the ones it learned from, which are drawn again into later rounds).
    """
    if context.standing.at_best:
        return ()
    summary = {item.name: item for item in context.summary}
    total = sum(item.mean_abs for item in context.summary)
    chosen: list[tuple[float, Recommendation]] = []
    for loss in LOSSES:
        item = summary.get(loss.feature)
        if item is None or not loss_happened(context, loss):
            continue
        if not _needs_it(item, catalogue) and cost(context, loss) < OUTCOME_ADVICE_RATE:
            continue
        words = f"{_why(context, loss)} {_advice_words(loss, context)}"
        advice = words.strip() + _direction_note(item, total, context)
        rec = Recommendation(feature=loss.feature, change=loss.change, advice=advice)
        chosen.append((cost(context, loss), rec))
    chosen.sort(key=lambda pair: -pair[0])
    return tuple(rec for _, rec in chosen)
