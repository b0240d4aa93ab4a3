"""`BudgetedMarkdown`: Textual's `Markdown` for text from outside, drawn within its budget.

Why: Textual draws a whole document in one go, and a reply of thousands of list items froze
the screen for minutes. This widget draws what `markdown_budget.budget_markdown` keeps: the
first page as its own document, at once, and each further page as a `Markdown` of its own
inside it, one after another with the event loop free between them (keys are answered while
the rest is drawn). Pages begin at a paragraph or a heading, so drawing them apart draws the
same blocks (`Markdown.append` is for a stream, and re-draws the block it continues). Links are
never followed.
"""

from __future__ import annotations

import asyncio
from typing import Any

from textual.widgets import Markdown

from wumpus_tui.markdown_budget import ShownMarkdown, budget_markdown

PAGE_PAUSE = 0.01
"""Seconds the event loop gets between two pages (a key, a frame)."""


class BudgetedMarkdown(Markdown):
    """Markdown from outside (an explanation, a consent text), cut by cost, drawn by page."""

    def __init__(self, markdown: str, **kwargs: Any) -> None:
        """`markdown` as written; `kwargs` go to `Markdown` (links are not opened)."""
        self.shown: ShownMarkdown = budget_markdown(markdown)
        """What is drawn of it (its pages, whether it was cut)."""
        kwargs.setdefault("open_links", False)
        super().__init__(self.shown.pages[0], **kwargs)
        self.first_drawn = asyncio.Event()
        """Set once the first page is drawn (benchmarks measure what follows)."""
        self.all_drawn = asyncio.Event()
        """Set once every page is drawn (tests and benchmarks wait for it)."""

    def on_mount(self) -> None:
        """Draw the other pages after the first (Textual's own mount, awaited before this
        handler runs, has drawn the first)."""
        self.first_drawn.set()
        if len(self.shown.pages) == 1:
            self.all_drawn.set()
            return
        self.run_worker(self._draw_rest(), group="markdown-pages", exclusive=True)

    async def _draw_rest(self) -> None:
        for page in self.shown.pages[1:]:
            await asyncio.sleep(PAGE_PAUSE)
            part = Markdown(page, open_links=self._open_links, classes="markdown-page")
            part.styles.padding = 0  # the page continues this document, whose frame is set
            part.styles.margin = 0
            await self.mount(part)
        self.all_drawn.set()
