"""The `openai` explainer: any OpenAI-compatible Chat Completions server (Ollama, vLLM, ...).

The `openai` SDK is imported inside the request; `max_retries=0` and our timeout replace its
defaults (600 s and 2 retries of its own), because DESIGN §8's budget is kept in one place.
"""

from __future__ import annotations

from engine.explanation.http_bounds import bounded_transport
from engine.explanation.llm import (
    SERVICE_NAMES,
    LLMExplainer,
    Request,
    failure_for_exception,
    failure_for_status,
)
from engine.explanation.settings import ExplainerSettings

SERVICE = SERVICE_NAMES["openai"]
KEY_VARIABLE = "OPENAI_API_KEY"
PLACEHOLDER_KEY = "not-needed"
"""Local servers need no key, but the SDK refuses to start without one."""

SYSTEM_MESSAGE = (
    "You explain what a learning agent has learned, for non-experts. "
    "Answer with exactly one JSON object, and nothing else."
)


def openai_request(settings: ExplainerSettings) -> Request:
    """A request function sending one prompt to the Chat Completions endpoint of `settings`."""

    def request(prompt: str, timeout: float, feature_names: tuple[str, ...]) -> str | None:
        import openai

        key = settings.openai_api_key.reveal() if settings.openai_api_key else PLACEHOLDER_KEY
        client = openai.OpenAI(
            api_key=key,
            base_url=settings.openai_base_url,
            timeout=timeout,
            max_retries=0,
            # Issue 12: a wall-clock deadline and a decoded-size cap (public option).
            http_client=openai.DefaultHttpxClient(transport=bounded_transport(timeout)),
        )
        try:
            completion = client.chat.completions.create(
                model=settings.openai_model,
                messages=[
                    {"role": "system", "content": SYSTEM_MESSAGE},
                    {"role": "user", "content": prompt},
                ],
                response_format={"type": "json_object"},
            )
        except openai.APIStatusError as error:
            headers = error.response.headers if error.response is not None else None
            raise failure_for_status(SERVICE, error.status_code, headers, KEY_VARIABLE) from None
        except Exception as error:  # any transport or parsing error: classified, never raised
            raise failure_for_exception(SERVICE, error, timeout) from None
        finally:
            client.close()
        try:
            return completion.choices[0].message.content
        except (AttributeError, IndexError, TypeError):
            return None  # no answer in the reply: read as malformed

    return request


def openai_explainer(settings: ExplainerSettings) -> LLMExplainer:
    """The OpenAI-compatible explainer for `settings`."""
    return LLMExplainer(
        backend="openai",
        model=settings.openai_model,
        settings=settings,
        request=openai_request(settings),
    )
