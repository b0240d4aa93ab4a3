"""`ShapChart`: the round's Shapley summary as a bar chart of importance with the direction.

Why a text chart: users reach the app over SSH; bars of block characters need no graphics and
read in monochrome, and the words (rises / falls / mixed / weak) say what the bar cannot.
"""

from __future__ import annotations

from collections.abc import Sequence

from rich.table import Table
from rich.text import Text
from textual.widgets import Static

from engine.attribution.summary import negligible_reason
from engine.attribution.types import FeatureSummary

FEATURE_LABELS = {
    "distance_to_goal": "to goal",
    "distance_to_hole": "to hole",
    "monster_location": "monster cell",
    "distance_to_monster": "to monster",
    "agent_location": "agent cell",
}
"""Short names for narrow terminals; the explanation uses the full descriptions."""

EFFECT_WORDS = {"rises": "↑ rises", "falls": "↓ falls"}
"""How the reward changes as the feature grows, in a word (with an arrow that repeats it)."""

NEGLIGIBLE_WORDS = {"mixed": "· mixed", "unclear": "· unclear", "weak": "· weak"}
"""Why a negligible feature has no direction: its reward rises and falls (mixed), it did not
vary over the visited states (unclear), or it hardly counts (weak); the explanation says the
same (`engine.attribution.summary.negligible_reason`)."""


def effect_word(item: FeatureSummary, total: float) -> str:
    """The effect column: a direction, or why there is none."""
    if item.effect == "negligible":
        return NEGLIGIBLE_WORDS[negligible_reason(item.direction, item.mean_abs, total)]
    return EFFECT_WORDS.get(item.effect, item.effect)


BAR_WIDTH = 8


def bar(fraction: float, width: int = BAR_WIDTH) -> str:
    """A horizontal bar of eighth blocks, `fraction` (0..1) of `width` cells long."""
    eighths = round(max(0.0, min(1.0, fraction)) * width * 8)
    full, part = divmod(eighths, 8)
    partial = " ▏▎▍▌▋▊▉"[part] if part else ""
    return ("█" * full + partial).ljust(width)


def shap_table(summary: Sequence[FeatureSummary]) -> Table:
    """The chart as a Rich table: label, importance bar, share, effect."""
    table = Table(box=None, show_header=True, header_style="bold", pad_edge=False, expand=False)
    table.add_column("feature", no_wrap=True)
    table.add_column("importance", no_wrap=True)
    table.add_column("effect", no_wrap=True)
    total = sum(item.mean_abs for item in summary) or 1.0
    biggest = max((item.mean_abs for item in summary), default=0.0) or 1.0
    for item in sorted(summary, key=lambda s: -s.mean_abs):
        share = item.mean_abs / total
        style = "bold" if item.effect != "negligible" else "dim"
        table.add_row(
            FEATURE_LABELS.get(item.name, item.name),
            Text(f"{bar(item.mean_abs / biggest)} {share:4.0%}", style=style),
            Text(effect_word(item, total), style=style),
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
