"""The `openai` explainer: any OpenAI-compatible Chat Completions server (Ollama, vLLM, ...).

The `openai` SDK is imported inside the request; `max_retries=0` and our timeout replace its
defaults (600 s and 2 retries of its own), because DESIGN §8's budget is kept in one place.

Structured output (DESIGN §8): the reply is asked for as `response_format` `json_schema`
(strict), built from the reply model (`engine.explanation.structured`); a server that refuses
it (HTTP 400 or 422) is asked again with `json_object`, then in free text, and the explainer
remembers the last form the server accepted. The same model validates the reply every time.
"""

from __future__ import annotations

import time
from typing import Any

from engine.explanation.http_bounds import bounded_transport
from engine.explanation.llm import (
    SERVICE_NAMES,
    LLMExplainer,
    Request,
    ServiceFailure,
    failure_for_exception,
    failure_for_status,
    reason_name,
)
from engine.explanation.settings import ExplainerSettings
from engine.explanation.structured import ServiceReply, openai_response_format

SERVICE = SERVICE_NAMES["openai"]
KEY_VARIABLE = "OPENAI_API_KEY"
PLACEHOLDER_KEY = "not-needed"
"""Local servers need no key, but the SDK refuses to start without one."""

SYSTEM_MESSAGE = (
    "You explain what a learning agent has learned, for non-experts. "
    "Answer with exactly one JSON object, and nothing else."
)

RESPONSE_FORMATS = ("json_schema", "json_object", "text")
"""The forms of reply asked for, most structured first; "text" sends no `response_format`."""

REFUSED_STATUSES = (400, 422)
"""What a server that does not support a `response_format` answers (vLLM: 400, others 422)."""

_MIN_SECONDS = 0.2
"""Below this much of the request's time left, a step down is not tried."""


def _response_format(form: str, feature_names: tuple[str, ...]) -> dict[str, Any] | None:
    if form == "json_schema":
        return openai_response_format(feature_names)
    if form == "json_object":
        return {"type": "json_object"}
    return None


def _missing_model_hint(failure: ServiceFailure, status: int, model: str) -> ServiceFailure:
    """A 404 names the model to fetch: a local Ollama without it answers exactly so."""
    if status != 404:
        return failure
    return ServiceFailure(
        f"{failure.message} With Ollama, fetch the model first: ollama pull {model}",
        retryable=False,
    )


def openai_request(settings: ExplainerSettings) -> Request:
    """A request function sending one prompt to the Chat Completions endpoint of `settings`."""
    accepted = {"form": 0}  # index into RESPONSE_FORMATS: the most structured form not refused

    def request(prompt: str, timeout: float, feature_names: tuple[str, ...]) -> ServiceReply:
        import openai

        key = settings.openai_api_key.reveal() if settings.openai_api_key else PLACEHOLDER_KEY
        sampling: dict[str, Any] = {}
        if settings.temperature is not None:
            sampling["temperature"] = settings.temperature
        if settings.seed is not None:
            sampling["seed"] = settings.seed
        deadline = time.monotonic() + timeout
        while True:
            form = RESPONSE_FORMATS[accepted["form"]]
            left = deadline - time.monotonic()
            client = openai.OpenAI(
                api_key=key,
                base_url=settings.openai_base_url,
                timeout=left,
                max_retries=0,
                # Issue 12: a wall-clock deadline and a decoded-size cap (public option).
                http_client=openai.DefaultHttpxClient(transport=bounded_transport(left)),
            )
            extra: dict[str, Any] = dict(sampling)
            response_format = _response_format(form, feature_names)
            if response_format is not None:
                extra["response_format"] = response_format
            try:
                completion = client.chat.completions.create(
                    model=settings.openai_model,
                    messages=[
                        {"role": "system", "content": SYSTEM_MESSAGE},
                        {"role": "user", "content": prompt},
                    ],
                    **extra,
                )
            except openai.APIStatusError as error:
                status = error.status_code
                less_structured = accepted["form"] + 1 < len(RESPONSE_FORMATS)
                time_left = deadline - time.monotonic() > _MIN_SECONDS
                if status in REFUSED_STATUSES and less_structured and time_left:
                    accepted["form"] += 1  # the server refused this form: ask more plainly
                    continue
                headers = error.response.headers if error.response is not None else None
                failure = failure_for_status(SERVICE, status, headers, KEY_VARIABLE)
                raise _missing_model_hint(failure, status, settings.openai_model) from None
            except Exception as error:  # any transport or parsing error: classified, never raised
                raise failure_for_exception(SERVICE, error, timeout) from None
            finally:
                client.close()
            return ServiceReply(
                _content(completion),
                _record(completion, form, sampling),
                stop_reason=_stop_reason(completion),
            )

    return request


_FINISH_WORDS = {
    "length": "the answer was cut off at the model's length limit (finish reason 'length')",
    "content_filter": "the server's content filter withheld the answer",
    "tool_calls": "the model asked to call a tool instead of answering",
    "function_call": "the model asked to call a function instead of answering",
}
"""Chat Completions' `finish_reason`s that mean no finished answer, in plain words."""


def _stop_reason(completion: Any) -> str | None:
    """Why the server did not finish an answer (a refusal, a tool call, the length limit, a
    content filter), in plain words; None for a finished answer."""
    choices = getattr(completion, "choices", None)
    if not choices:
        return "the server sent no answer (no choices)"
    choice = choices[0]
    message = getattr(choice, "message", None)
    if getattr(message, "refusal", None):
        return "the model refused to answer"
    if getattr(message, "tool_calls", None) or getattr(message, "function_call", None):
        return _FINISH_WORDS["tool_calls"]
    reason = getattr(choice, "finish_reason", None)
    if not isinstance(reason, str) or reason in ("", "stop"):
        return None
    return _FINISH_WORDS.get(reason, f"the model stopped early ({reason_name(reason)})")


def _content(completion: Any) -> str | None:
    try:
        return completion.choices[0].message.content
    except (AttributeError, IndexError, TypeError):
        return None  # no answer in the reply: read as malformed


def _record(completion: Any, form: str, sampling: dict[str, Any]) -> dict[str, Any]:
    """What the explanation records: the model that answered, the sampling sent, the form."""
    answered = getattr(completion, "model", None)
    return {
        "answered_model": answered if isinstance(answered, str) and answered else None,
        "temperature": sampling.get("temperature"),
        "sampling_seed": sampling.get("seed"),
        "response_format": form,
    }


def openai_explainer(settings: ExplainerSettings) -> LLMExplainer:
    """The OpenAI-compatible explainer for `settings`."""
    return LLMExplainer(
        backend="openai",
        model=settings.openai_model,
        settings=settings,
        request=openai_request(settings),
    )
