"""The explainer's reply as one pydantic model: it builds both APIs' schemas and validates
every reply, whichever way the service was asked for it.

`reply_model(feature_names)` is the model. Its JSON Schema is sent as OpenAI's strict
`response_format` (`openai_response_format`) and, translated to Gemini's OpenAPI subset, as
Gemini's `response_schema` (`gemini_response_schema`); the same model then validates the
reply, so a server that honoured the schema, one that only promised JSON (`json_object`) and
one that answered in free text are all read by one set of rules. Validation is forgiving where
local models stray (labels in another case, unknown features, duplicates are dropped) and
strict where the reply would be useless (no text, no effects, no recommendations).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Annotated, Any, ClassVar, get_args

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    WithJsonSchema,
    create_model,
    field_validator,
)

from engine.attribution.types import Effect
from engine.explanation.types import Assessment, Change, Recommendation

EFFECTS: tuple[str, ...] = get_args(Effect)
ASSESSMENTS: tuple[str, ...] = get_args(Assessment)
CHANGES: tuple[str, ...] = get_args(Change)

REPLY_SCHEMA_NAME = "explanation_reply"
"""The schema's name in OpenAI's `response_format` (letters, digits, `_` and `-` only)."""


@dataclass(frozen=True)
class ServiceReply:
    """A backend's answer: the reply text, what the explanation should record about how it
    was asked and who answered (`Explanation` fields: `answered_model`, `temperature`,
    `sampling_seed`, `response_format`), and why the service stopped if it did not finish."""

    text: str | None
    record: dict[str, Any] = field(default_factory=dict)
    stop_reason: str | None = None
    """Why the service stopped, in plain words, when it did not finish an answer (a refusal,
    a safety block, a tool call, the length limit); None for a finished answer."""


class InvalidReply(ValueError):
    """The reply fails the reply model; the message says why in plain words."""


def _label(value: object, allowed: Sequence[str]) -> str | None:
    """`value` normalised to one of `allowed` ("Rises " -> "rises"), or None."""
    if not isinstance(value, str):
        return None
    word = value.strip().lower().replace(" ", "_").replace("-", "_")
    return word if word in allowed else None


def _labels_schema(names: Sequence[str], allowed: Sequence[str]) -> dict[str, Any]:
    return {
        "type": "object",
        "properties": {name: {"type": "string", "enum": list(allowed)} for name in names},
        "required": list(names),
        "additionalProperties": False,
    }


class ExplanationReply(BaseModel):
    """The structured part of an explainer's reply; subclassed per feature set by
    `reply_model`, which fills in `feature_names` and the fields' schemas."""

    model_config = ConfigDict(extra="ignore", frozen=True)

    feature_names: ClassVar[tuple[str, ...]] = ()

    markdown: str
    """The explanation for the person, in markdown."""
    effects: dict[str, str]
    """How the reward changes as each feature grows: rises, falls or negligible."""
    assessments: dict[str, str] = Field(default_factory=dict)
    """Whether each feature's effect is right, wrong or unclear for the task."""
    recommendations: tuple[Recommendation, ...]
    """At most one change per feature that the next demonstrations should show."""
    importance: tuple[str, ...] | None = None
    """The features from most to least important, as the explainer reads them."""

    @field_validator("markdown", mode="before")
    @classmethod
    def _some_text(cls, value: object) -> str:
        if not isinstance(value, str) or not value.strip():
            raise ValueError("the reply has no explanation text ('markdown')")
        return value.strip()

    @field_validator("effects", mode="before")
    @classmethod
    def _known_effects(cls, value: object) -> dict[str, str]:
        effects = cls._mapping(value, EFFECTS)
        if not effects:
            raise ValueError("the reply does not say how each feature acts ('effects')")
        return effects

    @field_validator("assessments", mode="before")
    @classmethod
    def _known_assessments(cls, value: object) -> dict[str, str]:
        return cls._mapping(value, ASSESSMENTS)

    @field_validator("recommendations", mode="before")
    @classmethod
    def _usable_recommendations(cls, value: object) -> tuple[Recommendation, ...]:
        if not isinstance(value, list):
            raise ValueError("the reply has no list of recommendations")
        out: list[Recommendation] = []
        seen: set[str] = set()
        for item in value:
            if not isinstance(item, dict):
                continue
            feature, change = item.get("feature"), _label(item.get("change"), CHANGES)
            advice = item.get("advice")
            if feature not in cls.feature_names or feature in seen or change is None:
                continue
            if not isinstance(advice, str) or not advice.strip():
                continue
            seen.add(feature)
            out.append(Recommendation(feature=feature, change=change, advice=advice.strip()))
        return tuple(out)

    @field_validator("importance", mode="before")
    @classmethod
    def _known_order(cls, value: object) -> tuple[str, ...] | None:
        if not isinstance(value, list):
            return None
        order = tuple(dict.fromkeys(n for n in value if n in cls.feature_names))
        return order or None

    @classmethod
    def _mapping(cls, raw: object, allowed: Sequence[str]) -> dict[str, str]:
        """The valid `feature -> label` entries of `raw` (unknown features and labels dropped)."""
        if not isinstance(raw, dict):
            return {}
        out: dict[str, str] = {}
        for key, value in raw.items():
            label = _label(value, allowed)
            if key in cls.feature_names and label is not None:
                out[key] = label
        return out


def _required() -> Any:
    return Field(default=None, validate_default=True)


@lru_cache(maxsize=16)
def reply_model(feature_names: tuple[str, ...]) -> type[ExplanationReply]:
    """The reply model for these features: their names become the schema's keys and enums."""
    names = list(feature_names)
    recommendation = {
        "type": "object",
        "properties": {
            "feature": {"type": "string", "enum": names},
            "change": {"type": "string", "enum": list(CHANGES)},
            "advice": {"type": "string"},
        },
        "required": ["feature", "change", "advice"],
        "additionalProperties": False,
    }
    ordered = {"type": "array", "items": {"type": "string", "enum": names}}

    def schema(json_schema: dict[str, Any]) -> WithJsonSchema:
        return WithJsonSchema(json_schema)

    reply = create_model(
        "ExplanationReply",
        __base__=ExplanationReply,
        # Defaults of None that are validated: a missing part gets the same plain reason as
        # an empty one.
        markdown=(Annotated[str, schema({"type": "string"})], _required()),
        effects=(Annotated[dict[str, str], schema(_labels_schema(names, EFFECTS))], _required()),
        assessments=(
            Annotated[dict[str, str], schema(_labels_schema(names, ASSESSMENTS))],
            Field(default_factory=dict),
        ),
        recommendations=(
            Annotated[
                tuple[Recommendation, ...], schema({"type": "array", "items": recommendation})
            ],
            _required(),
        ),
        importance=(Annotated[tuple[str, ...] | None, schema(ordered)], None),
    )
    reply.feature_names = tuple(feature_names)
    return reply


def validate_reply(data: dict[str, Any], feature_names: Sequence[str]) -> ExplanationReply:
    """`data` read by the reply model; `InvalidReply` with the first reason when it fails."""
    try:
        return reply_model(tuple(feature_names)).model_validate(data)
    except ValidationError as error:
        first = error.errors()[0]
        message = str(first.get("msg", "the reply does not have the expected form"))
        message = message.removeprefix("Value error, ")
        if first.get("type") == "missing":
            message = f"the reply has no '{first['loc'][0]}'"
        raise InvalidReply(message) from None


def reply_json_schema(feature_names: Sequence[str]) -> dict[str, Any]:
    """The reply model's JSON Schema, in the strict form OpenAI's structured outputs need:
    every property required, no other properties, no titles or defaults."""
    schema = reply_model(tuple(feature_names)).model_json_schema()
    return _strict(schema)


def _strict(node: Any) -> Any:
    if isinstance(node, dict):
        out = {k: _strict(v) for k, v in node.items() if k not in ("title", "default")}
        if out.get("type") == "object" and "properties" in out:
            out["required"] = list(out["properties"])
            out["additionalProperties"] = False
        return out
    if isinstance(node, list):
        return [_strict(item) for item in node]
    return node


def openai_response_format(feature_names: Sequence[str]) -> dict[str, Any]:
    """OpenAI's `response_format` for the reply: `json_schema`, strict."""
    return {
        "type": "json_schema",
        "json_schema": {
            "name": REPLY_SCHEMA_NAME,
            "strict": True,
            "schema": reply_json_schema(feature_names),
        },
    }


def gemini_response_schema(feature_names: Sequence[str]) -> dict[str, Any]:
    """The same schema in Gemini's OpenAPI subset: upper-case types, `property_ordering`,
    no `additionalProperties`; `importance` stays optional as before."""
    schema = _gemini(reply_json_schema(feature_names))
    schema["required"] = [name for name in schema["required"] if name != "importance"]
    return schema


def _gemini(node: Any) -> Any:
    if isinstance(node, list):
        return [_gemini(item) for item in node]
    if not isinstance(node, dict):
        return node
    out: dict[str, Any] = {}
    for key, value in node.items():
        if key == "additionalProperties":
            continue
        if key == "type" and isinstance(value, str):
            out[key] = value.upper()
        elif key == "properties":
            out[key] = {name: _gemini(child) for name, child in value.items()}
            out["property_ordering"] = list(value)
        else:
            out[key] = _gemini(value)
    return out
