"""`ShapChart`: the round's Shapley summary as bars of importance, each with what it does to
the agent in the chart's own words ("pulls toward the goal ✓").

Why a text chart: users reach the app over SSH; bars of block characters need no graphics and
read in monochrome. The words are the explanation's own (`engine.explanation.effect_words`:
one vocabulary for chart, text and Details); ✓ and ✗ say right or wrong without colour, and
are left out for an agent at its best, whose play the reward's shape no longer changes.
"""

from __future__ import annotations

from collections.abc import Sequence

from rich.table import Table
from rich.text import Text
from textual.widgets import Static

from engine.attribution.types import FeatureSummary
from engine.explanation.effect_words import effect_label, verdict
from engine.explanation.offline_words import TITLES

FEATURE_LABELS = TITLES
"""The features' names, as the explanation text writes them."""

RIGHT, WRONG = "✓", "✗"

LEGEND = f"{RIGHT} pulls the way the game rewards, {WRONG} the wrong way; a longer bar counts more."
"""The line under the chart."""

AT_BEST_LEGEND = (
    "The agent is at its best: how its reward is shaped no longer changes how it plays, so "
    "no pull is right or wrong. A longer bar counts more."
)
"""The line under the chart of an agent at its best (no feature is called wrong then)."""


def effect_word(item: FeatureSummary, total: float, *, at_best: bool = False) -> str:
    """What the feature does to the agent, in the explanation's words (`effect_words`), with
    ✓ or ✗ where there is a right direction (none for an agent at its best)."""
    label = effect_label(item, total)
    if item.effect == "negligible":
        return f"· {label}"
    found = verdict(item, at_best=at_best)
    return {"right": f"{label} {RIGHT}", "wrong": f"{label} {WRONG}"}.get(found, label)


BAR_WIDTH = 5


def bar(fraction: float, width: int = BAR_WIDTH) -> str:
    """A horizontal bar of eighth blocks, `fraction` (0..1) of `width` cells long."""
    eighths = round(max(0.0, min(1.0, fraction)) * width * 8)
    full, part = divmod(eighths, 8)
    partial = " ▏▎▍▌▋▊▉"[part] if part else ""
    return ("█" * full + partial).ljust(width)


def shap_table(summary: Sequence[FeatureSummary], *, at_best: bool = False) -> Table:
    """The chart as a Rich table: bar and share, then the feature's name over its effect."""
    table = Table(box=None, show_header=False, pad_edge=False, expand=False, padding=(0, 1, 0, 0))
    table.add_column("importance", no_wrap=True)
    table.add_column("feature")
    total = sum(item.mean_abs for item in summary) or 1.0
    biggest = max((item.mean_abs for item in summary), default=0.0) or 1.0
    for item in sorted(summary, key=lambda s: -s.mean_abs):
        share = item.mean_abs / total
        style = "bold" if item.effect != "negligible" else "dim"
        name = Text(FEATURE_LABELS.get(item.name, item.name), style="bold")
        table.add_row(
            Text(f"{bar(item.mean_abs / biggest)} {share:4.0%}", style=style),
            name + Text("\n") + Text(effect_word(item, total, at_best=at_best), style=style),
        )
    return table


class ShapChart(Static):
    """Shows a Shapley summary (attributes down: the screen hands it the records)."""

    def __init__(
        self,
        summary: Sequence[FeatureSummary] | None,
        *,
        at_best: bool = False,
        id: str | None = None,
    ):
        super().__init__(id=id)
        self.summary = tuple(summary or ())
        self.at_best = at_best

    def on_mount(self) -> None:
        """Draw the chart once; a round's summary never changes."""
        if self.summary:
            self.update(shap_table(self.summary, at_best=self.at_best))
        else:
            self.update("No Shapley values for this round.")
