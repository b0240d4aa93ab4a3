"""The closing questions: every answer field shows what is typed into it, at 80x24 too."""

from __future__ import annotations

from pathlib import Path

from textual import events
from textual.geometry import Region

from tests.tui.conftest import build_app, saved_session
from wumpus_tui.screens.interview import InterviewScreen
from wumpus_tui.widgets.answer_field import AnswerField


async def test_typed_answers_are_drawn(sessions_dir: Path) -> None:
    saved_session(sessions_dir, rounds=1)
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter", "f", "6")
        assert isinstance(app.screen, InterviewScreen)
        await pilot.press(*"yes")
        await pilot.pause()
        fields = list(app.screen.query(AnswerField))
        assert len(fields) == 6
        # A field under a bottom border keeps a row for its text.
        assert all(field.content_region.height >= 1 for field in fields)
        first = fields[0]
        assert first.value == "yes"
        lines = first.render_lines(Region(0, 0, first.size.width, first.size.height))
        assert "yes" in "".join(strip.text for strip in lines)


def _burst(app: object, keys: str | list[str]) -> None:
    """Send keys the way a fast typist or a laggy SSH link does: all at once, no waiting."""
    for key in keys:
        event = events.Key(key, key if len(key) == 1 else None)
        event.set_sender(app)
        app._driver.send_message(event)  # type: ignore[attr-defined]


async def test_type_ahead_after_enter_goes_to_the_next_question(sessions_dir: Path) -> None:
    saved_session(sessions_dir, rounds=1)
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter", "f", "6")
        _burst(app, [*"yes", "enter", *"a bit", "enter", *"no"])
        for _ in range(5):
            await pilot.pause()
        values = [field.value for field in app.screen.query(AnswerField)]
        assert values[:3] == ["yes", "a bit", "no"], values


async def test_enter_outside_an_answer_never_finishes_the_interview(sessions_dir: Path) -> None:
    saved_session(sessions_dir, rounds=1)
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter", "f", "6", *"yes", "shift+tab")  # off the answers
        assert not isinstance(app.screen.focused, AnswerField)
        await pilot.press("enter")
        assert isinstance(app.screen, InterviewScreen)
        assert app.screen.focused is app.screen.query_one("#answer-understood")
        assert app.session.interview is None or app.session.interview.completed_at is None


LONG = "It was hard to tell at first what the chart meant, then the explanation helped a lot"


async def test_a_long_answer_wraps_and_its_start_stays_in_sight(sessions_dir: Path) -> None:
    saved_session(sessions_dir, rounds=1)
    app = build_app(sessions_dir)
    async with app.run_test(size=(60, 20)) as pilot:
        await pilot.press("enter", "f", "6", *LONG)
        await pilot.pause()
        first = app.screen.query_one("#answer-understood", AnswerField)
        assert first.value == LONG
        assert first.content_region.height >= 2  # wrapped over rows, not scrolled sideways
        lines = first.render_lines(Region(0, 0, first.size.width, first.size.height))
        drawn = " ".join(strip.text.strip() for strip in lines)
        assert drawn.startswith("It was hard") and "helped a lot" in drawn


async def test_the_last_step_is_an_explicit_save(sessions_dir: Path) -> None:
    """Enter on the last question goes to "Save answers" and saves nothing; moving the focus
    away saves nothing either; Enter on the button saves and says so."""
    saved_session(sessions_dir, rounds=1)
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter", "f", "6", *"yes", *["enter"] * 6)
        screen = app.screen
        assert isinstance(screen, InterviewScreen)
        save = screen.query_one("#save-answers")
        assert screen.focused is save and "Save answers" in str(save.label)
        assert save.region.bottom <= screen.query_one("Footer").region.y  # in sight
        assert app.session.interview is None  # nothing saved by reaching the button
        await pilot.press("shift+tab", "shift+tab", "tab", "tab")  # focus away and back
        await pilot.pause()
        assert isinstance(app.screen, InterviewScreen) and app.session.interview is None
        assert app.screen.focused is save
        await pilot.press("enter")
        await pilot.pause()
        assert app.session.interview.completed_at is not None
        assert app.session.interview.answers == {"understood": "yes"}
