"""The closing questions: every answer field shows what is typed into it, at 80x24 too."""

from __future__ import annotations

from pathlib import Path

from textual import events
from textual.geometry import Region
from textual.widgets import Input

from tests.tui.conftest import build_app, saved_session
from wumpus_tui.screens.interview import InterviewScreen


async def test_typed_answers_are_drawn(sessions_dir: Path) -> None:
    saved_session(sessions_dir, rounds=1)
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter", "f", "6")
        assert isinstance(app.screen, InterviewScreen)
        await pilot.press(*"yes")
        await pilot.pause()
        fields = list(app.screen.query(Input))
        assert len(fields) == 6
        # A one-row field under a bottom border has no room left for its text.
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
        values = [field.value for field in app.screen.query(Input)]
        assert values[:3] == ["yes", "a bit", "no"], values


async def test_enter_outside_an_answer_never_finishes_the_interview(sessions_dir: Path) -> None:
    saved_session(sessions_dir, rounds=1)
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter", "f", "6", *"yes", "shift+tab")  # off the answers
        assert not isinstance(app.screen.focused, Input)
        await pilot.press("enter")
        assert isinstance(app.screen, InterviewScreen)
        assert app.screen.focused is app.screen.query_one("#answer-understood")
        assert app.session.interview is None or app.session.interview.completed_at is None
