"""The study report's PNG figures (matplotlib, Agg: no display needed).

Four figures, each written even while the study has no data yet (then it says so), so a
report of a study in progress has every file it links to: win rate by condition and round,
the differences between conditions, the games each participant needed, and the ratings.
matplotlib is imported here only, inside `write_figures` (`import engine` stays light).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from engine.loop.intervals import Interval
    from engine.study.report_data import ReportData

FIGURES = {
    "win_rate": "win_rate_by_round.png",
    "difference": "difference_by_round.png",
    "games": "games_needed.png",
    "ratings": "ratings.png",
}
"""The figure files, by what they show."""


def _errorbar(ax: Any, xs: list[float], found: list[Interval | None], label: str) -> None:
    """Means with their intervals as error bars (rounds without data left out)."""
    points = [(x, f) for x, f in zip(xs, found, strict=True) if f is not None]
    if not points:
        return
    ax.errorbar(
        [x for x, _ in points],
        [f.mean for _, f in points],
        yerr=[[f.mean - f.low for _, f in points], [f.high - f.mean for _, f in points]],
        marker="o",
        capsize=3,
        label=label,
    )


def _empty(ax: Any, words: str = "no data yet") -> None:
    ax.text(0.5, 0.5, words, ha="center", va="center", transform=ax.transAxes)


def write_figures(data: ReportData, folder: Path) -> dict[str, Path]:
    """Write the four figures into `folder`; their paths by `FIGURES` key."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from engine.loop.intervals import bootstrap_interval

    rounds = data.rounds
    written: dict[str, Path] = {}

    def save(key: str, fig: Any) -> None:
        path = folder / FIGURES[key]
        fig.tight_layout()
        fig.savefig(path, dpi=100)
        plt.close(fig)
        written[key] = path

    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for offset, condition in enumerate(data.conditions):
        xs = [r + 0.06 * (offset - 1) for r in rounds]
        _errorbar(ax, xs, [data.win_rate(condition, r) for r in rounds], condition)
    ax.axhline(data.optimum, color="grey", linestyle="--", linewidth=0.8, label="optimum")
    ax.set(xlabel="round", ylabel="agent's exact win rate", ylim=(0, 1.05))
    ax.set_title("Win rate by condition (mean, 95% interval over participants)", fontsize=10)
    if rounds:
        ax.set_xticks(rounds)
        ax.legend(fontsize=8)
    else:
        _empty(ax)
    save("win_rate", fig)

    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for offset, (first, second) in enumerate(data.pairs()):
        xs = [r + 0.06 * offset for r in rounds]
        found = [data.difference(first, second, r) for r in rounds]
        _errorbar(ax, xs, found, f"{first} − {second}")
    ax.axhline(0.0, color="grey", linewidth=0.8)
    ax.set(xlabel="round", ylabel="difference in win rate")
    ax.set_title("Differences between conditions (95% bootstrap interval)", fontsize=10)
    if rounds and data.pairs():
        ax.set_xticks(rounds)
        ax.legend(fontsize=8)
    else:
        _empty(ax, "no data yet" if data.pairs() else "one condition only")
    save("difference", fig)

    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    any_games = False
    for position, condition in enumerate(data.conditions):
        reached, _missing = data.games_needed(condition)
        if reached:
            any_games = True
            ax.scatter([position] * len(reached), reached, alpha=0.6)
            found = bootstrap_interval(reached)
            ax.errorbar(
                [position + 0.15],
                [found.mean],
                yerr=[[found.mean - found.low], [found.high - found.mean]],
                marker="D",
                color="black",
                capsize=3,
            )
    ax.set_xticks(range(len(data.conditions)), data.conditions)
    ax.set(ylabel="games given")
    ax.set_title(f"Games each participant needed (agent at {0.9:.0%} of the optimum)", fontsize=10)
    if not any_games:
        _empty(ax, "nobody has got there yet")
    save("games", fig)

    fig, (left, right) = plt.subplots(1, 2, figsize=(9.0, 4.0))
    for offset, condition in enumerate(data.conditions):
        xs = [r + 0.06 * (offset - 1) for r in rounds]
        found = [
            bootstrap_interval(v) if (v := data.ratings(condition, r)) else None for r in rounds
        ]
        _errorbar(left, xs, found, condition)
    left.set(xlabel="round", ylabel="perceived success (1-7)", ylim=(0.5, 7.5))
    left.set_title("How well the agent did, as rated", fontsize=10)
    if rounds:
        left.set_xticks(rounds)
        left.legend(fontsize=8)
    from engine.study.report_data import EXPLANATION_QUESTIONS

    width = 0.8 / max(1, len(data.conditions))
    any_answers = False
    for offset, condition in enumerate(data.conditions):
        for q, question in enumerate(EXPLANATION_QUESTIONS):
            values = data.explanation_ratings(condition, question)
            if not values:
                continue
            any_answers = True
            found = bootstrap_interval(values)
            right.bar(
                q + offset * width,
                found.mean,
                width,
                yerr=[[found.mean - found.low], [found.high - found.mean]],
                capsize=3,
                label=condition if q == 0 else None,
                color=f"C{offset}",
            )
    right.set_xticks(
        [q + width * (len(data.conditions) - 1) / 2 for q in range(len(EXPLANATION_QUESTIONS))],
        EXPLANATION_QUESTIONS,
    )
    right.set(ylabel="explanation rating (1-7)", ylim=(0, 7.5))
    right.set_title("Closing answers that start with 1-7", fontsize=10)
    if any_answers:
        right.legend(fontsize=8)
    else:
        _empty(right, "no rated answers yet")
    save("ratings", fig)
    return written
