"""The corrective games remind the user, in a line per change, what the last round asked."""

from __future__ import annotations

from engine.explanation.types import Recommendation
from wumpus_tui.reminders import reminder_phrase, reminder_text


def _rec(feature: str, change: str) -> Recommendation:
    return Recommendation(feature=feature, change=change, advice="long free text " * 20)


def test_each_change_reads_as_a_short_imperative() -> None:
    assert reminder_phrase(_rec("distance_to_monster", "farther")).startswith("keep away")
    assert reminder_phrase(_rec("distance_to_hole", "farther")) == "keep clear of the holes"
    assert reminder_phrase(_rec("distance_to_goal", "closer")) == "head for the goal"
    assert "the monster" in reminder_phrase(_rec("monster_location", "more_weight"))
    assert (
        reminder_phrase(_rec("agent_location", "less_weight")) == "let where you walk matter less"
    )


def test_text_lists_distinct_changes_and_never_the_free_text() -> None:
    recs = [
        _rec("distance_to_hole", "farther"),
        _rec("distance_to_monster", "farther"),
        _rec("distance_to_hole", "farther"),
    ]
    text = reminder_text(0, recs)
    assert text.splitlines() == [
        "Round 0 asked you to:",
        "• Keep clear of the holes.",
        "• Keep away from the monster: wait or go around.",
    ]
    assert "long free text" not in text


def test_no_recommendations_no_reminder() -> None:
    assert reminder_text(2, []) == ""
