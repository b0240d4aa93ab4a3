"""`ShapChart`: the round's Shapley summary as bars of importance, each with what it does to
the agent in the chart's own words ("pulls toward the goal ✓").

Why a text chart: users reach the app over SSH; bars of block characters need no graphics and
read in monochrome. Why words and marks rather than "rises / falls": for a distance, a reward
that falls as it grows draws the agent toward the thing, and asking a non-expert to invert a
sign in their head is asking them to misread the chart (issue 13). ✓ and ✗ say right or wrong
without colour; the feature names are the explanation's.
"""

from __future__ import annotations

from collections.abc import Sequence

from rich.table import Table
from rich.text import Text
from textual.widgets import Static

from engine.attribution.summary import negligible_reason
from engine.attribution.types import FeatureSummary
from engine.features import FEATURE_INTENT

FEATURE_LABELS = {
    "distance_to_goal": "Distance to the goal",
    "distance_to_hole": "Distance to the nearest hole",
    "monster_location": "Where the monster is",
    "distance_to_monster": "Distance to the monster",
    "agent_location": "Where the agent is",
}
"""The features' names, as the explanation text writes them."""

PULL_WORDS = {
    ("distance_to_goal", "falls"): "pulls toward the goal",
    ("distance_to_goal", "rises"): "pushes away from the goal",
    ("distance_to_hole", "falls"): "pushes toward the hole",
    ("distance_to_hole", "rises"): "keeps away from the hole",
    ("distance_to_monster", "falls"): "pulls toward the monster",
    ("distance_to_monster", "rises"): "keeps clear of the monster",
}
"""What a distance's direction does to the agent: a reward that falls as the distance grows
draws the agent toward the thing."""

LOCATION_WORDS = {
    "agent_location": "which square matters",
    "monster_location": "which square matters",
}
"""A location has no right direction (a cell number has no order that matters)."""

NEGLIGIBLE_WORDS = {
    "mixed": "· mixed: no clear pull",
    "unclear": "· unclear: too few seen",
    "weak": "· weak: hardly counts",
}
"""Why a negligible feature has no direction: its reward rises and falls (mixed), it did not
vary over the visited states (unclear), or it hardly counts (weak); the explanation says the
same (`engine.attribution.summary.negligible_reason`)."""

RIGHT, WRONG = "✓", "✗"

LEGEND = f"{RIGHT} pulls the way the game rewards, {WRONG} the wrong way; a longer bar counts more."
"""The line under the chart."""


def effect_word(item: FeatureSummary, total: float) -> str:
    """What the feature does to the agent, with ✓ or ✗ where there is a right direction."""
    if item.effect == "negligible":
        return NEGLIGIBLE_WORDS[negligible_reason(item.direction, item.mean_abs, total)]
    if item.name in LOCATION_WORDS:
        return LOCATION_WORDS[item.name]
    words = PULL_WORDS.get((item.name, item.effect))
    if words is None:
        return item.effect
    intent = FEATURE_INTENT.get(item.name)
    return f"{words} {RIGHT if item.effect == intent else WRONG}"


BAR_WIDTH = 5


def bar(fraction: float, width: int = BAR_WIDTH) -> str:
    """A horizontal bar of eighth blocks, `fraction` (0..1) of `width` cells long."""
    eighths = round(max(0.0, min(1.0, fraction)) * width * 8)
    full, part = divmod(eighths, 8)
    partial = " ▏▎▍▌▋▊▉"[part] if part else ""
    return ("█" * full + partial).ljust(width)


def shap_table(summary: Sequence[FeatureSummary]) -> Table:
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
            name + Text("\n") + Text(effect_word(item, total), style=style),
        )
    return table


class ShapChart(Static):
    """Shows a Shapley summary (attributes down: the screen hands it the records)."""

    def __init__(self, summary: Sequence[FeatureSummary] | None, *, id: str | None = None):
        super().__init__(id=id)
        self.summary = tuple(summary or ())

    def on_mount(self) -> None:
        """Draw the chart once; a round's summary never changes."""
        if self.summary:
            self.update(shap_table(self.summary))
        else:
            self.update("No Shapley values for this round.")
