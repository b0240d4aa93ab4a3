"""Issue 25, markdown that froze the UI within the character cap.

An LLM reply of 9,700 list items (38 KB) kept the results screen from appearing for minutes
and `q` unanswered; 13,000 paragraphs, 9,500 headings, a 500-column table and an unclosed
fence did the same on a smaller scale. Each is stored as a round's explanation here: the
results screen draws a bounded number of blocks, says the text was cut, and `q` saves and
quits. How fast, and how late keys are answered while it draws, is measured in
`benchmarks/bench_hostile_terminal.py`, not here.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from textual.widgets import Markdown
from textual.widgets._markdown import MarkdownBlock

from tests.tui.conftest import build_app, saved_session, wait_until
from wumpus_tui.markdown_budget import MARKDOWN_COST, budget_markdown
from wumpus_tui.screens.results import ResultsScreen
from wumpus_tui.widgets.budgeted_markdown import BudgetedMarkdown


def table(columns: int, rows: int) -> str:
    """A markdown table `columns` wide."""
    line = "|" + "|".join(f"c{i}" for i in range(columns)) + "|\n"
    rule = "|" + "|".join("-" for _ in range(columns)) + "|\n"
    return line + rule + line * rows


PAYLOADS = {
    "9,700 list items": "- x\n" * 9_700,
    "13,000 paragraphs": "p\n\n" * 13_000,
    "9,500 headings": "# h\n" * 9_500,
    "a 500-column table": table(500, 12),
    "an unclosed fence": "```python\n" + "x = 1  # a line of code\n" * 1_600,
    "nested quotes and lists": "> - > 1. > - x\n" * 2_500,
}


def test_every_payload_is_cut_by_its_cost() -> None:
    for name, text in PAYLOADS.items():
        shown = budget_markdown(text)
        assert shown.cut, name
        assert shown.cost <= MARKDOWN_COST, name
        assert shown.text.rstrip().endswith("the rest is in the session file.)*"), name


def test_an_ordinary_explanation_is_drawn_whole_and_at_once() -> None:
    text = json.loads((Path(__file__).parents[2] / "sessions/example-two-rounds.json").read_text())
    for record in text["rounds"]:
        markdown = record["explanation"]["markdown"]
        shown = budget_markdown(markdown)
        assert not shown.cut and shown.pages == (markdown,)


def test_a_fence_cut_inside_is_closed() -> None:
    shown = budget_markdown(PAYLOADS["an unclosed fence"])
    from markdown_it import MarkdownIt

    tokens = MarkdownIt("gfm-like").parse(shown.text)
    fences = [token for token in tokens if token.type == "fence"]
    assert len(fences) == 1
    assert "the rest is in the session file" not in fences[0].content  # the note is outside


def blocks(markdown: Markdown) -> int:
    """The markdown blocks drawn (each list item, paragraph, heading, table... counts)."""
    return len(markdown.query(MarkdownBlock))


@pytest.mark.parametrize("name", list(PAYLOADS))
async def test_the_results_screen_draws_a_bounded_reply_and_q_still_quits(
    tmp_path: Path, name: str
) -> None:
    folder = tmp_path / "sessions"
    folder.mkdir()
    session = saved_session(folder, rounds=1)
    path = folder / f"{session.id}.json"
    raw = json.loads(path.read_text())
    raw["rounds"][0]["explanation"]["markdown"] = PAYLOADS[name]
    path.write_text(json.dumps(raw))
    app = build_app(folder, session=session.id)
    async with app.run_test(size=(100, 30)) as pilot:
        await wait_until(pilot, lambda: isinstance(app.screen, ResultsScreen), timeout=60)
        shown = app.screen.query_one("#explanation", BudgetedMarkdown)
        await wait_until(pilot, shown.all_drawn.is_set, timeout=60)
        await pilot.pause()
        assert blocks(shown) <= MARKDOWN_COST + 5, blocks(shown)
        assert "The text is cut here" in shown.shown.text
        assert shown.shown.text.startswith(shown.source)  # the first page, then the others
        await pilot.press("q")
        await wait_until(pilot, lambda: not app.is_running, timeout=30)
    assert app.return_code == 0
