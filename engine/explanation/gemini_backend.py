"""The `gemini` explainer: Google's `google-genai` SDK, JSON reply with a response schema.

The SDK is imported inside the request (DESIGN: `import engine` must stay light); its own
retries are off and its timeout (milliseconds!) is set per request, because the retry and
time budget of DESIGN §8 is ours (`engine.explanation.llm`).
"""

from __future__ import annotations

from engine.explanation.http_bounds import bounded_transport
from engine.explanation.llm import (
    LLMExplainer,
    Request,
    ServiceFailure,
    failure_for_exception,
    failure_for_status,
    reason_name,
)
from engine.explanation.reply import response_schema
from engine.explanation.settings import ExplainerSettings
from engine.explanation.structured import ServiceReply

SERVICE = "Gemini"
KEY_VARIABLE = "GEMINI_API_KEY (or GOOGLE_API_KEY)"


def gemini_request(settings: ExplainerSettings) -> Request:
    """A request function sending one prompt to Gemini with `settings`' key, model and URL."""

    def request(prompt: str, timeout: float, feature_names: tuple[str, ...]) -> ServiceReply:
        if settings.gemini_api_key is None:
            raise ServiceFailure(
                f"No Gemini key is set. Put it in {KEY_VARIABLE}, or choose another explainer.",
                retryable=False,
            )
        from google import genai
        from google.genai import errors, types

        http_options = types.HttpOptions(
            base_url=settings.gemini_base_url,
            timeout=max(1, int(timeout * 1000)),
            retry_options=types.HttpRetryOptions(attempts=1),
            # Issue 12: a wall-clock deadline and a decoded-size cap (public option).
            client_args={"transport": bounded_transport(timeout)},
        )
        client = genai.Client(
            api_key=settings.gemini_api_key.reveal(), vertexai=False, http_options=http_options
        )
        config = types.GenerateContentConfig(
            response_mime_type="application/json",
            response_schema=response_schema(feature_names),
            temperature=settings.temperature,
            seed=settings.seed,
        )
        try:
            response = client.models.generate_content(
                model=settings.gemini_model, contents=prompt, config=config
            )
            answered = getattr(response, "model_version", None)
            record = {
                "answered_model": answered if isinstance(answered, str) and answered else None,
                "temperature": settings.temperature,
                "sampling_seed": settings.seed,
                "response_format": "response_schema",
            }
            return ServiceReply(response.text, record, stop_reason=_stop_reason(response))
        except errors.APIError as error:
            headers = getattr(error.response, "headers", None)
            raise failure_for_status(SERVICE, error.code, headers, KEY_VARIABLE) from None
        except Exception as error:  # any transport or parsing error: classified, never raised
            raise failure_for_exception(SERVICE, error, timeout) from None
        finally:
            client.close()

    return request


_SAFETY = {"SAFETY", "PROHIBITED_CONTENT", "BLOCKLIST", "SPII", "IMAGE_SAFETY"}
_TOOLS = {"MALFORMED_FUNCTION_CALL", "UNEXPECTED_TOOL_CALL", "TOO_MANY_TOOL_CALLS"}
_FINISHED = {"STOP", "FINISH_REASON_UNSPECIFIED", "NONE"}


def _stop_reason(response: object) -> str | None:
    """Why Gemini did not finish an answer (a blocked prompt, a safety block, the length
    limit, a tool call), in plain words; None for a finished answer."""
    feedback = getattr(response, "prompt_feedback", None)
    blocked = getattr(feedback, "block_reason", None)
    if blocked:
        return f"Gemini blocked the prompt ({reason_name(blocked)}) and sent no answer"
    candidates = getattr(response, "candidates", None)
    if not candidates:
        return "Gemini sent no answer (no candidates)"
    finish = getattr(candidates[0], "finish_reason", None)
    if finish is None:
        return None
    name = reason_name(finish)
    if name in _FINISHED:
        return None
    if name in _SAFETY:
        return f"Gemini's safety filter withheld the answer ({name})"
    if name == "RECITATION":
        return "Gemini withheld the answer: it repeated a source too closely (RECITATION)"
    if name == "MAX_TOKENS":
        return "the answer was cut off at the model's length limit (MAX_TOKENS)"
    if name in _TOOLS:
        return f"the model tried to call a tool instead of answering ({name})"
    return f"the model stopped early ({name})"


def gemini_explainer(settings: ExplainerSettings) -> LLMExplainer:
    """The Gemini explainer for `settings` (the key may be missing: it then falls back)."""
    return LLMExplainer(
        backend="gemini",
        model=settings.gemini_model,
        settings=settings,
        request=gemini_request(settings),
    )
