"""Read an LLM's reply into an `Explanation`, and the JSON schema the reply must follow.

LLMs are asked for exactly one JSON object (DESIGN §8); replies come fenced, wrapped in prose,
or broken, so this module is the one place that decides what counts as a usable reply.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import Any, get_args

from engine.attribution.types import Effect
from engine.explanation.types import Assessment, Backend, Change, Explanation, Recommendation

EFFECTS: tuple[str, ...] = get_args(Effect)
ASSESSMENTS: tuple[str, ...] = get_args(Assessment)
CHANGES: tuple[str, ...] = get_args(Change)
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


def _label(value: object, allowed: Sequence[str]) -> str | None:
    """`value` normalised to one of `allowed` ("Rises " -> "rises"), or None."""
    if not isinstance(value, str):
        return None
    word = value.strip().lower().replace(" ", "_").replace("-", "_")
    return word if word in allowed else None


def _mapping(raw: object, names: Sequence[str], allowed: Sequence[str]) -> dict[str, str]:
    """The valid `feature -> label` entries of `raw` (unknown features and labels dropped)."""
    if not isinstance(raw, dict):
        return {}
    out: dict[str, str] = {}
    for key, value in raw.items():
        label = _label(value, allowed)
        if key in names and label is not None:
            out[key] = label
    return out


def _recommendations(raw: object, names: Sequence[str]) -> tuple[Recommendation, ...]:
    """The valid recommendations of `raw`, at most one per feature, in the reply's order."""
    out: list[Recommendation] = []
    seen: set[str] = set()
    for item in raw if isinstance(raw, list) else []:
        if not isinstance(item, dict):
            continue
        feature, change = item.get("feature"), _label(item.get("change"), CHANGES)
        advice = item.get("advice")
        if feature not in names or feature in seen or change is None:
            continue
        if not isinstance(advice, str) or not advice.strip():
            continue
        seen.add(feature)
        out.append(Recommendation(feature=feature, change=change, advice=advice.strip()))
    return tuple(out)


def parse_reply(
    text: str | None, *, backend: Backend, model: str, feature_names: Sequence[str]
) -> Explanation:
    """The `Explanation` in an LLM's reply `text` (checks not yet run).

    The structured part needs a non-empty `markdown`, an `effects` object with at least one
    valid entry and a `recommendations` list; anything less raises `MalformedReply`.
    """
    if text is None or not text.strip():
        raise MalformedReply("the reply was empty")
    if len(text) > MAX_REPLY_CHARS:
        raise MalformedReply(f"the reply is longer than {MAX_REPLY_CHARS // 1024} KB")
    data = extract_json_object(text)
    markdown = data.get("markdown")
    if not isinstance(markdown, str) or not markdown.strip():
        raise MalformedReply("the reply has no explanation text ('markdown')")
    effects = _mapping(data.get("effects"), feature_names, EFFECTS)
    if not effects:
        raise MalformedReply("the reply does not say how each feature acts ('effects')")
    if not isinstance(data.get("recommendations"), list):
        raise MalformedReply("the reply has no list of recommendations")
    importance_raw = data.get("importance")
    importance = None
    if isinstance(importance_raw, list):
        importance = tuple(dict.fromkeys(n for n in importance_raw if n in feature_names))
    return Explanation(
        backend=backend,
        model=model,
        markdown=markdown.strip(),
        effects=effects,  # type: ignore[arg-type]
        assessments=_mapping(data.get("assessments"), feature_names, ASSESSMENTS),  # type: ignore[arg-type]
        recommendations=_recommendations(data.get("recommendations"), feature_names),
        importance=importance or None,
    )


def response_schema(feature_names: Sequence[str]) -> dict[str, Any]:
    """The reply's schema in Gemini's OpenAPI subset (upper-case types, enums, ordering)."""

    def labels(allowed: Sequence[str]) -> dict[str, Any]:
        return {
            "type": "OBJECT",
            "properties": {n: {"type": "STRING", "enum": list(allowed)} for n in feature_names},
            "required": list(feature_names),
            "property_ordering": list(feature_names),
        }

    return {
        "type": "OBJECT",
        "properties": {
            "markdown": {"type": "STRING"},
            "effects": labels(EFFECTS),
            "assessments": labels(ASSESSMENTS),
            "recommendations": {
                "type": "ARRAY",
                "items": {
                    "type": "OBJECT",
                    "properties": {
                        "feature": {"type": "STRING", "enum": list(feature_names)},
                        "change": {"type": "STRING", "enum": list(CHANGES)},
                        "advice": {"type": "STRING"},
                    },
                    "required": ["feature", "change", "advice"],
                    "property_ordering": ["feature", "change", "advice"],
                },
            },
            "importance": {
                "type": "ARRAY",
                "items": {"type": "STRING", "enum": list(feature_names)},
            },
        },
        "required": ["markdown", "effects", "assessments", "recommendations"],
        "property_ordering": [
            "markdown",
            "effects",
            "assessments",
            "recommendations",
            "importance",
        ],
    }
