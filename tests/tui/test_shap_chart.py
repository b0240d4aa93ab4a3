"""The Shapley chart says, in a word, how each feature moves the reward, or why it does not."""

from __future__ import annotations

from rich.console import Console

from engine.attribution.types import FeatureSummary
from wumpus_tui.widgets.shap_chart import bar, shap_table


def _item(name: str, mean_abs: float, effect: str, rho: float | None) -> FeatureSummary:
    return FeatureSummary(
        name=name, mean=0.0, std=1.0, mean_abs=mean_abs, direction=rho, effect=effect
    )


def _rows(summary: list[FeatureSummary]) -> list[str]:
    console = Console(width=60, record=True, color_system=None)
    console.print(shap_table(summary))
    return [line.rstrip() for line in console.export_text().splitlines()[1:]]


def test_directions_in_words_most_important_first() -> None:
    rows = _rows(
        [
            _item("distance_to_goal", 1.0, "falls", -0.9),
            _item("distance_to_hole", 3.0, "negligible", 0.1),  # big but no clear sign
            _item("distance_to_monster", 0.1, "negligible", 0.8),  # clear sign, too small
            _item("agent_location", 1.5, "rises", 0.5),
            _item("monster_location", 0.9, "negligible", None),  # did not vary: no sign
        ]
    )
    assert [row.split()[0:2] for row in rows] == [
        ["to", "hole"],
        ["agent", "cell"],
        ["to", "goal"],
        ["monster", "cell"],
        ["to", "monster"],
    ]
    assert rows[3].endswith("· unclear")
    assert rows[0].endswith("· mixed") and "46%" in rows[0]
    assert rows[1].endswith("↑ rises") and rows[2].endswith("↓ falls")
    assert rows[4].endswith("· weak")


def test_bar_lengths_in_eighths() -> None:
    assert bar(1.0) == "█" * 8
    assert bar(0.0) == " " * 8
    assert bar(0.5 + 1 / 64) == "████▏   "
