"""Help lists the keys people need, in their words: no sideways scrolling, moves together."""

from __future__ import annotations

import html
from pathlib import Path

from tests.tui.conftest import build_app, play_one, saved_session
from wumpus_tui.screens.help import HelpScreen, keys_of


async def test_game_help_keeps_the_moves_together_and_drops_widget_internals(
    sessions_dir: Path,
) -> None:
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("n", "enter")
        rows = keys_of(app.screen)
        words = [description for _, description in rows]
        assert words[:5] == ["Move left", "Move down", "Move right", "Move up", "Restart game"]
        await pilot.press("question_mark")
        assert isinstance(app.screen, HelpScreen)
        text = " ".join(str(s.render()) for s in app.screen.query("Static"))
        assert "walk into the edge of the map" in text
        await pilot.press("escape")
        await play_one(pilot, app)  # a finished board: Space is now a footer key
        assert ("Space / Enter", "Next game") in keys_of(app.screen)


async def test_results_help_has_no_sideways_or_copy_keys(sessions_dir: Path) -> None:
    saved_session(sessions_dir, rounds=1)
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")
        rows = dict((description, keys) for keys, description in keys_of(app.screen))
        assert rows["Watch the agent play"] == "w"
        assert rows["Switch between the explanation and the chart and rounds"] == "Tab / Shift+Tab"
        assert rows["Page Down"] == "PgDn"
        for noise in ("Scroll Left", "Scroll Right", "Page Left", "Copy selected text"):
            assert noise not in rows


async def test_f1_opens_help_where_question_mark_is_a_letter(sessions_dir: Path) -> None:
    saved_session(sessions_dir, rounds=1)
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter", "f", "6", "question_mark")  # the closing questions
        assert not isinstance(app.screen, HelpScreen)
        assert app.screen.query_one("#answer-understood").value == "?"
        await pilot.press("f1")
        assert isinstance(app.screen, HelpScreen)


async def test_help_gives_the_rules_the_scoring_and_how_to_read_the_results(
    sessions_dir: Path,
) -> None:
    saved_session(sessions_dir, rounds=1)
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter", "question_mark")
        rules = str(app.screen.query_one("#help-rules").render())
        for words in ("+50 the goal", "−1 a step", "−10 caught", "−5 a hole", "after 100 steps"):
            assert words in rules
        # The monster turns back at random (DESIGN §3), and an ending move asks first.
        assert "one square a turn along its path (+) and turns back at random" in rules
        assert "asks first: the same key again makes it" in rules
        reading = str(app.screen.query_one("#help-reading").render())
        assert "✓" in reading and "✗" in reading and "Timed out" in reading


async def test_the_first_game_screen_gives_the_scoring_and_the_steps_left(
    sessions_dir: Path,
) -> None:
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("n", "enter")
        goal = str(app.screen.query_one("#demo-goal").render())
        assert "+50 the goal, −1 a step, −10 caught, −5 a hole" in goal
        assert "moves one square a turn along its path (+) and turns back at random" in goal
        assert "A game ends after 100 steps" in goal
        assert "0 · 100 left" in str(app.screen.query_one("#demo-steps").render())
        await pilot.press("right")
        assert "1 · 99 left" in str(app.screen.query_one("#demo-steps").render())


async def test_game_help_names_the_keys_that_wait_for_a_game_to_end(sessions_dir: Path) -> None:
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("n", "enter", "question_mark")
        await pilot.press("pagedown")  # below the keys shown first
        await pilot.pause()
        text = html.unescape(app.export_screenshot()).replace("\xa0", " ")
        assert "Leave that game out of learning" in text and "Your games" in text
