"""How much of a markdown text the app draws: bounded by what it costs Textual to draw it.

Why: characters are a poor measure. Textual's `Markdown` makes widgets per block, and a list
item costs several (about six paragraphs' worth), so an LLM reply of 9,700 list items (38 KB,
well under the character cap) kept the results screen from appearing for minutes, took 2 GB
and left `q` unanswered; 13,000 paragraphs, 9,500 headings, a 500-column table and an
unclosed fence of thousands of lines did the same on a smaller scale. Here a text is cut by
its cost, counted line by line without parsing it (markdown-it takes about a second for 40 KB
on a busy machine, too long for the event loop): every line may start at most the blocks its
prefix says (quote markers, list markers, a heading, a paragraph), a table row costs one per
cell, a code line a tenth. That is an upper bound of what the parser will make, so the cut
text costs at most `MARKDOWN_COST`; a note says it was cut and where the rest is. The shown
text is split into pages at paragraph or heading starts (a list or table stays in one page),
and `BudgetedMarkdown` draws them one after another, so keys are answered between pages.

One place for every markdown shown from outside: the results' explanation, a study's consent.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

MARKDOWN_CHARS = 40_000
"""Longest markdown shown (a stored 1.1 MB explanation took 19 s to draw)."""

MARKDOWN_COST = 200
"""Most a shown text may cost, in paragraphs' worth: above the offline explainer's longest
explanation (18 list items, 12 paragraphs and headings: 141); a few seconds of drawing on a
busy 2-core machine at worst (figures in `benchmarks/bench_hostile_terminal.py`)."""

FIRST_PAGE_COST = 160
"""Most the first page costs: every explanation the explainers write fits in it, so they are
drawn at once, as before; only a longer text is drawn in further pages."""

PAGE_COST = 20
"""Most each later page costs (a list or table longer than this stays whole in its page)."""

LIST_ITEM_COST = 6
"""A list item draws as several nested widgets: about six paragraphs' worth."""

CODE_LINES_PER_COST = 5
"""Lines of a fenced or indented code block drawn for the cost of one paragraph."""

CUT_NOTE = "*(The text is cut here: {why}; the rest is in the session file.)*"
"""The note after a cut text."""

TOO_COSTLY = "it has more lists, headings, tables or paragraphs than the screen can draw at once"
"""Why a text was cut by its cost."""

_FENCE = re.compile(r" {0,3}(`{3,}|~{3,})")
_QUOTE = re.compile(r" {0,3}> ?")
_ITEM = re.compile(r" {0,3}(?:[-+*]|\d{1,9}[.)])(?: +|$)")
_HEADING = re.compile(r" {0,3}#{1,6}(?: |$)")
_TABLE_ROW = re.compile(r" {0,3}\|")


@dataclass(frozen=True)
class ShownMarkdown:
    """What is drawn of a text: its pages in order, whether (and why) it was cut."""

    pages: tuple[str, ...]
    """The shown text in pages (joined, they are the text shown, the note included)."""
    cost: int
    """What the shown part costs (at most `MARKDOWN_COST`, the note aside)."""
    cut: bool
    """The text was cut (the last page ends with the note)."""

    @property
    def text(self) -> str:
        """The shown text in one piece."""
        return "".join(self.pages)


def _line_cost(line: str) -> tuple[int, str]:
    """The most blocks `line` can start, and where a page may begin with it (outside code):
    "paragraph" (after a blank line), "heading" or "item" (a top-level list item: a list cut
    into pages draws the same bullets), else "" (inside a block)."""
    rest, cost, markers = line, 0, 0
    while True:  # quote and list markers nest: "> - > 1. text" opens four blocks
        quote = _QUOTE.match(rest)
        if quote:
            rest, cost, markers = rest[quote.end() :], cost + 1, markers + 2
            continue
        item = _ITEM.match(rest)
        if item:
            rest, cost, markers = rest[item.end() :], cost + LIST_ITEM_COST, markers + 1
            continue
        break
    if _TABLE_ROW.match(rest) or (rest.count("|") >= 2 and cost == 0):
        return cost + rest.count("|") + 1, ""
    at_margin = not line[:1].isspace()
    if markers == 1 and at_margin:
        return cost + (1 if rest.strip() else 0), "item"
    if markers or not at_margin:
        return cost + (1 if rest.strip() else 0), ""
    if _HEADING.match(rest):
        return 1, "heading"
    return (1, "paragraph") if rest.strip() else (0, "")


def budget_markdown(
    markdown: str,
    *,
    budget: int = MARKDOWN_COST,
    first_page_cost: int = FIRST_PAGE_COST,
    page_cost: int = PAGE_COST,
    chars: int = MARKDOWN_CHARS,
) -> ShownMarkdown:
    """The part of `markdown` to draw: at most `chars` characters costing at most `budget`,
    cut at a line (a code block cut inside is closed), with a note when anything is left out.
    """
    char_cut = len(markdown) > chars
    if char_cut:
        end = markdown.rfind("\n", 0, chars)
        markdown = markdown[: end if end > chars // 2 else chars]
    pages: list[str] = []
    page: list[str] = []
    page_spent = spent = 0
    fence: str | None = None  # the open fence's marker, while inside one
    code_lines = 0
    after_blank = True
    cut = char_cut
    over = False
    for line in markdown.splitlines(keepends=True):
        stripped = line.rstrip("\n")
        starts_page = False
        if fence is not None:
            code_lines += 1
            cost = 1 if code_lines % CODE_LINES_PER_COST == 0 else 0
            if stripped.strip().startswith(fence):
                fence, cost = None, 0
        elif (opening := _FENCE.match(stripped)) is not None:
            fence, code_lines, cost = opening.group(1)[:3], 0, 1
            starts_page = after_blank and not stripped[:1].isspace()
        elif stripped.startswith("    ") and after_blank and stripped.strip():
            cost = 1  # an indented code block (or a paragraph's continuation: counted alike)
        else:
            cost, start = _line_cost(stripped)
            starts_page = start in ("heading", "item") or (start == "paragraph" and after_blank)
            if start == "paragraph" and not after_blank:
                cost = 0  # a paragraph's next line
        if spent + cost > budget:
            cut = over = True
            break
        limit = page_cost if pages else first_page_cost
        if starts_page and page and page_spent + cost > limit:
            pages.append("".join(page))
            page, page_spent = [], 0
        page.append(line)
        spent += cost
        page_spent += cost
        after_blank = not stripped.strip() and fence is None
    if cut:
        closing = f"\n{fence}\n" if fence is not None else ""
        if page and not page[-1].endswith("\n"):
            closing = "\n" + closing
        why = TOO_COSTLY if over else f"it is longer than {chars:,} characters"
        note = CUT_NOTE.format(why=why)
        page.append(f"{closing}\n\n{note}\n")
    if page:
        pages.append("".join(page))
    return ShownMarkdown(tuple(pages) or ("",), spent, cut)
