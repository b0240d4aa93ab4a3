"""The one place that makes outside text safe to store, render and print (issue 12).

Text that comes from outside the program (LLM replies, session files, file names, interview
answers, model names) may hold terminal escapes (`ESC ] 0 ; title BEL`, `ESC [ 2 J`, OSC 8
links, OSC 52 clipboard writes), C1 controls that terminals read as escapes (U+009B is CSI),
or bidirectional overrides (U+202E) that make text read differently from what it is. Every
such text passes `safe_text` before it is kept; `matching_text` is the stricter form the
advice checks read, so a zero-width space or a Cyrillic look-alike cannot hide a phrase.
No pydantic here (the app's first frame imports this); `engine.safe_field` holds the
pydantic field type. All functions here run in linear time (one `str.translate`, regexes
without nested repeats).
"""

from __future__ import annotations

import re
import unicodedata
from functools import cache
from typing import Any

_BIDI_CONTROLS = "\u061c\u200e\u200f\u202a\u202b\u202c\u202d\u202e\u2066\u2067\u2068\u2069"
"""Arabic letter mark, LRM/RLM, the embeddings and overrides, and the isolates."""

_DELETE = {
    **{code: None for code in range(0x00, 0x20) if chr(code) not in "\n\t"},
    0x7F: None,
    **{code: None for code in range(0x80, 0xA0)},
    **{ord(ch): None for ch in _BIDI_CONTROLS},
}
"""C0 controls but newline and tab, DEL, C1 controls, and the bidi controls: all dropped."""

_ESCAPE_SEQUENCE = re.compile(
    r"\x1b\][^\x07\x1b\x9c]*(?:\x07|\x1b\\|\x9c)?"  # OSC ... BEL or ST (titles, links, OSC 52)
    r"|\x9d[^\x07\x1b\x9c]*(?:\x07|\x1b\\|\x9c)?"  # the same with the C1 introducer
    r"|(?:\x1b\[|\x9b)[0-?]*[ -/]*[@-~]?"  # CSI (clear screen, colours, cursor moves)
    r"|\x1b[PX^_][^\x1b\x9c]*(?:\x1b\\|\x9c)?"  # DCS, SOS, PM, APC strings
    r"|\x1b[ -/]*[0-~]?"  # any other two-character escape
)
"""Whole escape sequences, so that no payload (a title, a URL, clipboard data) is kept."""


def safe_text(text: str) -> str:
    """`text` without escape sequences, control characters (but newline and tab) or bidi
    controls; carriage returns become newlines ("\\r\\n" one newline).

    Why: such characters are terminal commands or make text read as something else; they
    have no place in what the program stores or shows.
    """
    if not isinstance(text, str):
        return text
    if "\r" in text:
        text = text.replace("\r\n", "\n").replace("\r", "\n")
    if "\x1b" in text or "\x9b" in text or "\x9d" in text:
        text = _ESCAPE_SEQUENCE.sub("", text)
    return text.translate(_DELETE)


def safe_line(text: str) -> str:
    """`safe_text` on one line: newlines and tabs become spaces (names, list entries)."""
    return " ".join(safe_text(text).replace("\t", " ").split("\n"))


_CONFUSABLES = str.maketrans(
    {
        # Cyrillic and Greek letters that look like Latin ones (lower and upper case).
        "а": "a", "е": "e", "о": "o", "р": "p", "с": "c", "у": "y", "х": "x", "і": "i",
        "ј": "j", "ѕ": "s", "һ": "h", "ԁ": "d", "ԛ": "q", "ԝ": "w", "ү": "y", "ӏ": "l",
        "А": "A", "В": "B", "Е": "E", "К": "K", "М": "M", "Н": "H", "О": "O", "Р": "P",
        "С": "C", "Т": "T", "Х": "X", "У": "Y", "І": "I", "Ј": "J", "Ѕ": "S",
        "α": "a", "ε": "e", "ι": "i", "κ": "k", "ν": "v", "ο": "o", "ρ": "p", "τ": "t",
        "υ": "u", "χ": "x", "Α": "A", "Β": "B", "Ε": "E", "Η": "H", "Ι": "I", "Κ": "K",
        "Μ": "M", "Ν": "N", "Ο": "O", "Ρ": "P", "Τ": "T", "Χ": "X", "Υ": "Y", "Ζ": "Z",
        "\u2019": "'", "\u2018": "'", "\u02bc": "'",
    }
)  # fmt: skip
"""Look-alike letters mapped to the Latin letters they imitate (NFKC leaves them alone)."""


def matching_text(text: str) -> str:
    """`text` as the advice checks read it: safe, NFKC-normalised, format characters (zero-width
    spaces and joiners, soft hyphens) removed, look-alike letters made Latin.

    Why (issue 12): "let the wum\\u200bpus eat you" or a Cyrillic "о" in "monster" must be
    caught like the plain words.
    """
    text = unicodedata.normalize("NFKC", safe_text(text))
    return text.translate(_format_characters()).translate(_CONFUSABLES)


@cache
def _format_characters() -> dict[int, None]:
    """A `str.translate` table deleting every format character (category Cf), built once."""
    return {code: None for code in range(0x110000) if unicodedata.category(chr(code)) == "Cf"}


_LONE_SURROGATE = re.compile("[\ud800-\udfff]")


def holds_lone_surrogate(value: Any, *, max_depth: int | None = None) -> bool:
    """True if any string (or key) in a JSON-like value holds a lone surrogate.

    Why (issue 7): `json` turns a `\\ud800` escape into a str that loads into any plain str
    field but can never be written as UTF-8, so every later save would fail. The one walker
    for session files (`engine.session.codec`) and free-form fields (`check_plain_json`).
    With `max_depth`, a value nested deeper raises ValueError (a deep one breaks every later
    deep copy). Iterative, so a hostile file cannot exhaust the stack here either.
    """
    stack: list[tuple[Any, int]] = [(value, 0)]
    while stack:
        item, depth = stack.pop()
        if max_depth is not None and depth > max_depth:
            raise ValueError(f"is nested more than {max_depth} levels deep")
        if isinstance(item, str):
            if _LONE_SURROGATE.search(item):
                return True
        elif isinstance(item, dict):
            stack.extend((key, depth + 1) for key in item)
            stack.extend((child, depth + 1) for child in item.values())
        elif isinstance(item, (list, tuple)):
            stack.extend((child, depth + 1) for child in item)
    return False
