"""The Shapley chart says, in its own words, what each feature does to the agent (issue 13)."""

from __future__ import annotations

from rich.console import Console

from engine.attribution.types import FeatureSummary
from engine.explanation.offline_words import TITLES as EXPLANATION_TITLES
from wumpus_tui.widgets.shap_chart import FEATURE_LABELS, bar, shap_table


def _item(name: str, mean_abs: float, effect: str, rho: float | None) -> FeatureSummary:
    return FeatureSummary(
        name=name, mean=0.0, std=1.0, mean_abs=mean_abs, direction=rho, effect=effect
    )


def _text(summary: list[FeatureSummary], width: int = 40) -> str:
    console = Console(width=width, record=True, color_system=None)
    console.print(shap_table(summary))
    return console.export_text()


def _pairs(text: str) -> list[tuple[str, str]]:
    """(feature name, effect words) per feature, most important first."""
    lines = [line.rstrip() for line in text.splitlines() if line.strip()]
    return [(lines[i][11:].strip(), lines[i + 1].strip()) for i in range(0, len(lines), 2)]


def test_distances_in_the_charts_own_words_with_marks_not_colour() -> None:
    text = _text(
        [
            _item("distance_to_goal", 3.0, "falls", -0.9),
            _item("distance_to_hole", 2.0, "falls", -0.8),
            _item("distance_to_monster", 1.0, "rises", 0.7),
        ]
    )
    assert _pairs(text) == [
        ("Distance to the goal", "pulls toward the goal ✓"),
        ("Distance to the nearest hole", "pushes toward the hole ✗"),
        ("Distance to the monster", "keeps clear of the monster ✓"),
    ]
    assert "rises" not in text and "falls" not in text


def test_wrong_directions_are_marked_wrong() -> None:
    pairs = _pairs(
        _text(
            [
                _item("distance_to_goal", 3.0, "rises", 0.9),
                _item("distance_to_monster", 1.0, "falls", -0.7),
            ]
        )
    )
    assert pairs == [
        ("Distance to the goal", "pushes away from the goal ✗"),
        ("Distance to the monster", "pulls toward the monster ✗"),
    ]


def test_no_direction_says_why_and_locations_have_no_mark() -> None:
    pairs = dict(
        _pairs(
            _text(
                [
                    _item("distance_to_hole", 3.0, "negligible", 0.1),  # big, no clear sign
                    _item("agent_location", 1.5, "rises", 0.5),
                    _item("monster_location", 0.9, "negligible", None),  # did not vary
                    _item("distance_to_monster", 0.1, "negligible", 0.8),  # too small
                ]
            )
        )
    )
    assert pairs["Distance to the nearest hole"].startswith("· mixed")
    assert pairs["Where the agent is"] == "which square matters"
    assert pairs["Where the monster is"].startswith("· unclear")
    assert pairs["Distance to the monster"].startswith("· weak")


def test_the_names_are_the_explanations() -> None:
    assert FEATURE_LABELS == EXPLANATION_TITLES


def test_the_chart_fits_the_side_panel() -> None:
    summary = [
        _item("distance_to_hole", 3.0, "rises", 0.9),
        _item("distance_to_monster", 2.0, "rises", 0.9),
        _item("distance_to_goal", 1.0, "rises", 0.9),
    ]
    assert all(len(line.rstrip()) <= 39 for line in _text(summary, width=80).splitlines())


def test_bar_lengths_in_eighths() -> None:
    assert bar(1.0) == "█" * 5
    assert bar(0.0) == " " * 5
    assert bar(0.5 + 1 / 40) == "██▋  "


def test_chart_text_and_details_speak_of_an_effect_in_one_vocabulary() -> None:
    """The hand-played session read "mixed: no clear pull" in the chart and "read as
    negligible" in the Details part: now the three say the same words, marks included."""
    from engine.explanation.offline import offline_explanation
    from tests.engine.explanation.explanation_helpers import make_context
    from wumpus_tui.widgets.shap_chart import effect_word

    rhos = {
        "distance_to_goal": 0.05,  # mixed
        "distance_to_hole": 0.5,
        "monster_location": None,  # unclear
        "distance_to_monster": -0.62,  # wrong
        "agent_location": 0.44,
    }
    context = make_context(rhos)
    markdown = offline_explanation(context).markdown
    text, details = markdown.split("## Details")
    total = sum(item.mean_abs for item in context.summary)
    for item in context.summary:
        words = effect_word(item, total).removeprefix("· ")
        label = words.removesuffix(" ✓").removesuffix(" ✗")
        title = EXPLANATION_TITLES[item.name]
        detail = next(line for line in details.splitlines() if line.startswith(f"- {title}:"))
        assert detail.endswith(f": {words}"), (detail, words)
        readings = text.split("## What the values say about the model")[1]
        reading = next(line for line in readings.splitlines() if line.startswith(f"- **{title}**"))
        assert f"*{label}*" in reading, (reading, label)
    assert "negligible" not in markdown and "read as" not in markdown
