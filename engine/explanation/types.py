"""What every explainer returns (DESIGN §8): markdown, the structured part, checks, who wrote it."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from engine.attribution.types import Effect
from engine.safe_field import FeatureName, SafeText

Backend = Literal["offline", "gemini", "openai"]
Assessment = Literal["right", "wrong", "unclear"]
Change = Literal["closer", "farther", "more_weight", "less_weight"]
CheckKind = Literal[
    "contradiction",
    "failure_advice",
    "malformed",
    "information",
    "error",
    "needless_change",
    "against_figures",
    "self_contradiction",
]
ResponseFormat = Literal["json_schema", "json_object", "text", "response_schema"]
"""How a structured reply was asked for (OpenAI-compatible forms, then Gemini's)."""


class Recommendation(BaseModel):
    """One change the explainer asks of the next demonstrations."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    feature: FeatureName
    change: Change
    advice: SafeText = Field(description="what to do differently, in plain words")


class Check(BaseModel):
    """A finding about an explanation, shown to the user next to its text.

    `contradiction`: a claimed effect opposes the computed direction; `failure_advice`: the
    text advises failing on purpose; `malformed`: the reply had no usable structured part;
    `information`: e.g. a claim about a negligible feature; `error`: the explainer failed;
    `needless_change`: a change asked of an agent at its best (or a feature called wrong
    then); `against_figures`: a claim that the agent ignores the goal, the monster or the
    holes while it never loses that way; `self_contradiction`: two pieces of advice that pull
    opposite ways.
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    kind: CheckKind
    feature: FeatureName | None = None
    message: SafeText = Field(description="one or two sentences a non-expert understands")


class Explanation(BaseModel):
    """An explanation of one round, from any explainer, with the checks run on it."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    backend: Backend
    model: SafeText = Field(description="model name, e.g. 'gemini-2.5-flash' or 'offline-rules-1'")
    markdown: SafeText
    effects: dict[FeatureName, Effect] = Field(default_factory=dict)
    assessments: dict[FeatureName, Assessment] = Field(default_factory=dict)
    recommendations: tuple[Recommendation, ...] = ()
    importance: tuple[FeatureName, ...] | None = None
    checks: tuple[Check, ...] = ()
    fallback_from: Backend | None = Field(
        default=None, description="set when this offline text replaced a failed LLM reply"
    )
    answered_model: SafeText | None = Field(
        default=None,
        description="the model name the service answered with (it may differ from `model`, "
        "e.g. a dated version or an alias resolved); None for the offline explainer",
    )
    temperature: float | None = Field(
        default=None, description="the sampling temperature sent; None: the service's default"
    )
    sampling_seed: int | None = Field(
        default=None, description="the sampling seed sent (OpenAI-compatible servers); None: none"
    )
    response_format: ResponseFormat | None = Field(
        default=None,
        description="how the structured reply was asked for: 'json_schema', 'json_object' or "
        "'text' (OpenAI-compatible), 'response_schema' (Gemini); None for the offline explainer",
    )
