"""Read an LLM's reply into an `Explanation`, and the JSON schema the reply must follow.

LLMs are asked for exactly one JSON object (DESIGN §8); replies come fenced, wrapped in prose,
or broken, so this module is the one place that decides what counts as a usable reply.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import Any

from engine.explanation.structured import (
    ASSESSMENTS,
    CHANGES,
    EFFECTS,
    InvalidReply,
    gemini_response_schema,
    validate_reply,
)
from engine.explanation.types import Backend, Explanation

__all__ = [
    "ASSESSMENTS",
    "CHANGES",
    "EFFECTS",
    "MalformedReply",
    "extract_json_object",
    "parse_reply",
    "response_schema",
]

MAX_REPLY_CHARS = 256 * 1024
"""Longest reply text read (issue 12: a 5 MB reply kept the advice checks busy for minutes);
the HTTP transport caps the bytes (`http_bounds.MAX_REPLY_BYTES`), this caps any text."""

MAX_CANDIDATES = 20
"""At most this many fenced blocks are tried as JSON."""


class MalformedReply(ValueError):
    """The reply has no usable structured part; the message says why, in plain words."""


def fenced_blocks(text: str, limit: int = MAX_CANDIDATES) -> list[str]:
    """The bodies of the ``` fences of `text` (a `json` tag dropped), at most `limit`.

    A scan with `str.find`, linear in the text (issue 12: the regular expression it replaces
    took 80 s on "```json" followed by 100,000 newlines).
    """
    blocks: list[str] = []
    start = 0
    while len(blocks) < limit:
        opening = text.find("```", start)
        if opening < 0:
            break
        body = opening + 3
        if text.startswith(("json", "JSON"), body):
            body += 4
        closing = text.find("```", body)
        if closing < 0:
            break
        blocks.append(text[body:closing].strip())
        start = closing + 3
    return blocks


def extract_json_object(text: str) -> dict[str, Any]:
    """The JSON object in `text`: bare, inside a ```json fence, or between prose.

    Raises `MalformedReply` when there is none (why: some local models add prose or fences
    even when asked for JSON only).
    """
    candidates = [text.strip()]
    candidates += fenced_blocks(text)
    first, last = text.find("{"), text.rfind("}")
    if 0 <= first < last:
        candidates.append(text[first : last + 1])
    for candidate in candidates:
        try:
            value = json.loads(candidate)
        except (json.JSONDecodeError, RecursionError):
            continue
        if isinstance(value, dict):
            return value
    raise MalformedReply("the reply is not a JSON object")


def parse_reply(
    text: str | None, *, backend: Backend, model: str, feature_names: Sequence[str]
) -> Explanation:
    """The `Explanation` in an LLM's reply `text` (checks not yet run).

    The reply model (`engine.explanation.structured`) validates it, whether the service
    followed the schema or not: a non-empty `markdown`, an `effects` object with at least one
    valid entry and a `recommendations` list; anything less raises `MalformedReply`.
    """
    if text is None or not text.strip():
        raise MalformedReply("the reply was empty")
    if len(text) > MAX_REPLY_CHARS:
        raise MalformedReply(f"the reply is longer than {MAX_REPLY_CHARS // 1024} KB")
    try:
        reply = validate_reply(extract_json_object(text), feature_names)
    except InvalidReply as invalid:
        raise MalformedReply(str(invalid)) from None
    return Explanation(
        backend=backend,
        model=model,
        markdown=reply.markdown,
        effects=reply.effects,  # type: ignore[arg-type]
        assessments=reply.assessments,  # type: ignore[arg-type]
        recommendations=reply.recommendations,
        importance=reply.importance,
    )


def response_schema(feature_names: Sequence[str]) -> dict[str, Any]:
    """The reply's schema in Gemini's OpenAPI subset (upper-case types, enums, ordering),
    built from the same reply model that OpenAI's `response_format` comes from."""
    return gemini_response_schema(feature_names)
