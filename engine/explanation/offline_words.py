"""The offline explanation's sentences that only report (DESIGN §8): feature titles, the
round's results, how the training games ended, and the details part with the numbers.

Kept apart from `offline.py`, which decides what to advise, so each file does one thing.
"""

from __future__ import annotations

from engine.attribution.types import FeatureSummary
from engine.evaluation_result import EvaluationResult
from engine.explanation.context import OUTCOME_WORDS, ExplanationContext
from engine.explanation.effect_words import effect_label, verdict
from engine.explanation.game_words import drawn_again_words
from engine.explanation.standing import AT_BEST_MARGIN, Standing

TITLES = {
    "distance_to_goal": "Distance to the goal",
    "distance_to_hole": "Distance to the nearest hole",
    "monster_location": "Where the monster is",
    "distance_to_monster": "Distance to the monster",
    "agent_location": "Where the agent is",
}


def title(name: str) -> str:
    """A feature's heading in plain words."""
    return TITLES.get(name, name.replace("_", " ").capitalize())


def share(item: FeatureSummary, total: float) -> str:
    """The feature's share of the total importance, as a percentage."""
    return f"{item.mean_abs / total:.0%}" if total > 0 else "0%"


def direction_number(item: FeatureSummary) -> str:
    """The direction statistic for the details part: −1 to +1, or 'not defined'."""
    return "not defined" if item.direction is None else f"{item.direction:+.2f}"


def results_text(evaluation: EvaluationResult, previous: tuple[EvaluationResult, ...]) -> str:
    """The round's results in words, with the trend against the round before."""
    games = (
        "In every possible game"
        if evaluation.episodes == 0
        else (f"In {evaluation.episodes} test games")
    )
    text = (
        f"{games} the agent won {evaluation.win_rate:.0%} of the time, was eaten by the monster "
        f"in {evaluation.eaten_rate:.0%}, fell into a hole in {evaluation.hole_rate:.0%} and "
        f"ran out of moves in {evaluation.timeout_rate:.0%} (average points per game: "
        f"{evaluation.mean_return:.1f})."
    )
    if previous:
        before = previous[-1].win_rate
        now = evaluation.win_rate
        if abs(now - before) < 0.005:
            text += f" The win rate is the same as last round ({before:.0%})."
        else:
            word = "up" if now > before else "down"
            text += f" The win rate is {word} from {before:.0%} last round."
    if evaluation.win_rate < 0.5:
        text += " It does not play well yet."
    return text


def training_games_text(context: ExplanationContext) -> str:
    """How the training games ended, and the games left out, in a sentence or two."""
    counts = context.training_outcomes
    total = sum(counts.values())
    text = ""
    if total:
        won = counts.get("goal", 0)
        text = f"The agent learned from {total} of your games; {won} of them reached the goal."
        lost = [
            f"{counts[o]} {OUTCOME_WORDS[o]}"
            for o in ("eaten", "hole", "timeout")
            if counts.get(o, 0)
        ]
        if lost:
            text += f" Of the others, {', '.join(lost)}."
    again = drawn_again_words(context.training_games, context.first_round_games)
    if again:
        text += f" Drawn again from earlier rounds: {again}."
    if context.excluded_games:
        names = ", ".join(context.excluded_games)
        them = "it" if len(context.excluded_games) == 1 else "them"
        text += f" You left {names} out of learning, so the agent did not learn from {them}."
    return text.strip()


MARKS = {"right": " ✓", "wrong": " ✗", "none": ""}
"""The chart's marks for right and wrong, in the Details part too."""


def details_lines(
    summary: tuple[FeatureSummary, ...], total: float, standing: Standing | None = None
) -> list[str]:
    """The numbers behind the words, for whoever wants them (a details part, DESIGN §8),
    each feature read in the chart's words and marks, and the standing's figures."""
    lines = [
        "## Details",
        "",
        "Importance is each feature's share of the average absolute Shapley value; direction "
        "is the rank correlation of the feature's value with its Shapley value, from −1 (the "
        "score falls as the value grows) to +1 (it rises); under ±0.2, or under 5% importance, "
        "a feature has no clear pull.",
        "",
    ]
    at_best = standing is not None and standing.at_best
    for item in summary:
        mark = MARKS[verdict(item, at_best=at_best)]
        lines.append(
            f"- {title(item.name)}: importance {share(item, total)}, direction "
            f"{direction_number(item)}: {effect_label(item, total)}{mark}"
        )
    if standing is not None:
        lines += [
            "",
            f"Best win rate on this map (exact): {standing.best:.1%}; the agent's (exact where "
            f"known): {standing.agent.win_rate:.1%}; at its best: "
            f"{'yes' if at_best else 'no'} (within {100 * AT_BEST_MARGIN:g} points of the best, "
            "never out of moves).",
        ]
    return lines
