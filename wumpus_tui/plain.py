"""Outside text as plain Textual `Content`: never read as markup, never a terminal escape.

Why (issue 12): a session named `Dana [/dev] pilot`, an error quoting the path `[/x]` or a
model name with brackets was parsed as Textual markup and crashed every later start with a
MarkupError; every string that comes from a file, a folder or a service goes through here.
"""

from __future__ import annotations

from textual.content import Content

from engine.text_safety import safe_line, safe_text


def plain(text: str) -> Content:
    """`text` (made safe) as literal content: brackets stay brackets."""
    return Content(safe_text(text))


def plain_line(text: str) -> Content:
    """`text` on one line (newlines and tabs as spaces), made safe, as literal content."""
    return Content(safe_line(text))
