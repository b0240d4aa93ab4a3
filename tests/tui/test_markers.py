"""A `›` marks the chosen session and the focused field, so they read without colour
(NO_COLOR, a monochrome terminal, a plain-text view; issue 13)."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.tui.conftest import build_app, saved_session


def _prompts(listing: object) -> list[str]:
    return [str(listing.get_option_at_index(i).prompt) for i in range(listing.option_count)]


def _line_text(widget: object, y: int) -> str:
    return widget.render_line(y).text


async def test_the_chosen_session_carries_a_marker_that_follows_the_arrows(
    sessions_dir: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("NO_COLOR", "1")
    saved_session(sessions_dir, "Alice", demonstrations=3)
    saved_session(sessions_dir, "Bob", demonstrations=5)
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        listing = app.screen.query_one("#sessions")
        prompts = _prompts(listing)
        assert [p[:2] for p in prompts] == ["› ", "  "]
        assert _line_text(listing, 0).startswith("› ")  # drawn, not only in the data
        await pilot.press("down")
        assert [p[:2] for p in _prompts(listing)] == ["  ", "› "]
        await pilot.press("enter")
        assert app.session.name == prompts[1][2:].split(" — ")[0]


async def test_the_focused_field_carries_a_marker(sessions_dir: Path) -> None:
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("n")
        labels = {label.for_id: label for label in app.screen.query("FieldLabel")}
        assert str(labels["name"].render()).startswith("› Name")
        assert str(labels["world"].render()).startswith("  World")
        await pilot.press("tab")
        assert str(labels["name"].render()).startswith("  Name")
        assert str(labels["world"].render()).startswith("› World")


async def test_the_question_being_answered_carries_a_marker(sessions_dir: Path) -> None:
    saved_session(sessions_dir, rounds=1)
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter", "f", "6", *"yes", "enter")
        marked = [str(q.render()) for q in app.screen.query("FieldLabel")]
        assert [m[:2] for m in marked[:3]] == ["  ", "› ", "  "]


async def test_all_four_examples_show_at_80x24(sessions_dir: Path, tmp_path: Path) -> None:
    examples = tmp_path / "examples"
    examples.mkdir()
    for k in range(4):  # names long enough to take two lines each, like the shipped ones
        saved_session(examples, f"Example {k}: naive demonstrations, a long name", rounds=1)
    saved_session(sessions_dir, "Alice", demonstrations=3)
    app = build_app(sessions_dir, examples_dir=examples)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        listing = app.screen.query_one("#examples")
        assert listing.option_count == 4
        lines = listing.region.height - 2  # inside its border
        assert listing.virtual_size.height <= lines, "an example is below the fold"
        assert listing.region.bottom <= 23  # above the footer


async def test_a_resumed_game_names_the_last_game(sessions_dir: Path) -> None:
    session = saved_session(sessions_dir, demonstrations=7)
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")
        last = str(app.screen.query_one("#demo-last").render())
        assert "—" not in last
        demo = session.demonstrations[-1]
        assert last.startswith("Last game: game 7, you ") and f"after {demo.length} step" in last


async def test_only_the_focused_list_of_the_home_screen_carries_the_marker(
    sessions_dir: Path, tmp_path: Path
) -> None:
    """Two lists, one marker: it shows where Enter goes (a marker in both left it unclear)."""
    saved_session(sessions_dir, "Alice", demonstrations=3)
    examples = tmp_path / "examples"
    examples.mkdir()
    saved_session(examples, "Example", rounds=1)
    app = build_app(sessions_dir, examples_dir=examples)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        sessions, shown = app.screen.query_one("#sessions"), app.screen.query_one("#examples")

        def marked() -> list[str]:
            return [p for listing in (sessions, shown) for p in _prompts(listing) if p[:2] == "› "]

        assert app.screen.focused is sessions and marked() == _prompts(sessions)[:1]
        await pilot.press("e")  # to the examples: the marker goes with the focus
        assert app.screen.focused is shown and marked() == _prompts(shown)[:1]
        await pilot.press("shift+tab")
        assert app.screen.focused is sessions and marked() == _prompts(sessions)[:1]
