"""Issue 25, hostile LLM servers on 127.0.0.1, both APIs through their real SDKs.

- a 302 or 307 to another port: Gemini re-sent its key there, OpenAI its whole prompt; now
  no request reaches the other origin and the message says why in plain words;
- HTTP_PROXY captured requests to 127.0.0.1: loopback never goes through a proxy;
- a key echoed by the server (in the text, in the model's name) reached the results screen:
  every reply is redacted as it arrives, so nothing shown, logged, saved or exported has it;
- a model name holding an OSC 52 clipboard write was stored as it came;
- a refusal, a tool call, a content filter, a blocked prompt, a safety block and the length
  limit were reported as "the reply was empty" or "not a JSON object";
- a lying Content-Length was reported as "did not finish within 16.6948 seconds".
"""

from __future__ import annotations

import dataclasses
import json
import logging
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest

from engine.explanation import ExplainerSettings, make_explainer
from engine.explanation.types import Explanation
from tests.engine.explanation.explanation_helpers import (
    FakeLLMServer,
    good_reply,
    make_context,
    serving,
)
from tests.hostile.hostile_server import HostileServer, hostile

KEY = "sk-test-ECHOED-0123456789abcdef"
APIS = ("openai", "gemini")
PATHS = {
    "openai": "/v1/chat/completions",
    "gemini": "/v1beta/models/gemini-2.5-flash:generateContent",
}
PROXY_VARIABLES = ("HTTP_PROXY", "HTTPS_PROXY", "ALL_PROXY", "NO_PROXY")


@pytest.fixture(autouse=True)
def _environment(monkeypatch: pytest.MonkeyPatch) -> None:
    """The key in the environment, as a user has it; no proxy unless a test sets one."""
    for name in PROXY_VARIABLES:
        monkeypatch.delenv(name, raising=False)
        monkeypatch.delenv(name.lower(), raising=False)
    monkeypatch.setenv("GEMINI_API_KEY", KEY)
    monkeypatch.setenv("OPENAI_API_KEY", KEY)


def explainer(api: str, url: str, timeout: float = 2.0) -> Any:
    """An explainer for `api` at `url` (the key sent as the user's), fast retries."""
    env = {
        "WUMPUS_TUI_EXPLAINER": api,
        "GEMINI_API_KEY": KEY,
        "OPENAI_API_KEY": KEY,
        "WUMPUS_TUI_GEMINI_BASE_URL": url,
        "WUMPUS_TUI_OPENAI_BASE_URL": f"{url}/v1",
        "WUMPUS_TUI_LLM_TIMEOUT": str(timeout),
    }
    settings = ExplainerSettings.from_env(env)
    return make_explainer(dataclasses.replace(settings, backoff=0.01, total_budget=6.0))


def fallback_message(explanation: Explanation) -> str:
    """The check saying why the built-in text replaced the service's."""
    assert explanation.backend == "offline" and explanation.fallback_from is not None
    found = [c.message for c in explanation.checks if c.kind in ("error", "malformed")]
    assert found, explanation.checks
    return found[0]


@contextmanager
def answering(api: str, text: str, **body: Any) -> Iterator[FakeLLMServer]:
    """A server whose reply holds `text` (and `body`'s fields merged into the API's JSON)."""
    fake = FakeLLMServer(api=api)
    reply = fake.api_body(text)
    reply.update(body)
    fake.script = [("raw", 200, json.dumps(reply).encode())]
    with serving(fake):
        yield fake


# -- redirects ----------------------------------------------------------------------------


@pytest.mark.parametrize("status", [302, 307])
@pytest.mark.parametrize("api", APIS)
def test_a_redirect_to_another_origin_is_never_followed(api: str, status: int) -> None:
    with answering(api, json.dumps(good_reply())) as elsewhere:
        front = FakeLLMServer(
            api=api, script=[("status", status, {"Location": elsewhere.url + PATHS[api]})]
        )
        with serving(front):
            explanation = explainer(api, front.url).explain(make_context())
    assert front.requests, "the first request was sent"
    assert elsewhere.requests == []  # was: the key (Gemini) or the prompt (OpenAI) re-sent
    message = fallback_message(explanation)
    assert f"redirect (HTTP {status}) to another address" in message, message
    assert "never followed" in message and elsewhere.url in message


@pytest.mark.parametrize("api", APIS)
def test_a_redirect_within_the_same_origin_is_followed(api: str) -> None:
    fake = FakeLLMServer(api=api)
    fake.script = [
        ("status", 307, {"Location": PATHS[api] + "?again=1"}),
        ("reply", json.dumps(good_reply())),
    ]
    with serving(fake):
        explanation = explainer(api, fake.url).explain(make_context())
    assert explanation.backend == api, explanation.checks
    assert len(fake.requests) == 2 and fake.requests[1].path.endswith("?again=1")


# -- proxies ------------------------------------------------------------------------------


@pytest.mark.parametrize("host", ["127.0.0.1", "localhost"])
@pytest.mark.parametrize("variable", ["HTTP_PROXY", "ALL_PROXY", "http_proxy"])
@pytest.mark.parametrize("api", APIS)
def test_loopback_never_goes_through_a_proxy(
    api: str, variable: str, host: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    with hostile(HostileServer("reply", api=api, text=json.dumps(good_reply()))) as proxy:
        monkeypatch.setenv(variable, proxy.url)
        with answering(api, json.dumps(good_reply())) as local:
            url = local.url.replace("127.0.0.1", host)
            explanation = explainer(api, url).explain(make_context())
    assert explanation.backend == api, explanation.checks
    assert proxy.connections == 0  # was: the proxy got the key and the study data
    assert len(local.requests) == 1


# -- keys echoed --------------------------------------------------------------------------


@pytest.mark.parametrize("api", APIS)
def test_a_key_the_server_echoes_is_redacted_before_anything_sees_it(
    api: str, tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    from tests.faults.fault_helpers import sample_session

    echoed = f"Your request had Authorization: Bearer {KEY} and x-goog-api-key {KEY.lower()}."
    reply = good_reply(markdown=f"## Echo\n{echoed}")
    reply["recommendations"][0]["advice"] = f"Send {KEY} again."
    model = {"model": f"m-{KEY}"} if api == "openai" else {"modelVersion": f"m-{KEY}"}
    caplog.set_level(logging.DEBUG)
    with answering(api, json.dumps(reply), **model) as fake:
        explanation = explainer(api, fake.url).explain(make_context())
    assert explanation.backend == api, explanation.checks
    shown = explanation.model_dump_json()  # what every screen, export and file is made from
    assert KEY not in shown and KEY.lower() not in shown and "[redacted]" in shown
    assert explanation.answered_model == "m-[redacted]"
    assert KEY not in caplog.text
    session = sample_session(4, 1).with_round_changes(0, explanation=explanation)
    assert KEY.encode() not in session.to_json_bytes()  # redacted before the file's guard


async def test_an_echoed_key_never_reaches_the_results_screen(tmp_path: Path) -> None:
    # The round's session goes from the worker to the screen in memory: only the file's bytes
    # were redacted, so the screen showed `Bearer sk-test-...`.
    from textual.widgets import Markdown

    from engine.session import session_status
    from tests.tui.conftest import build_app, saved_session, wait_until
    from tests.tui.fakes import fill_round
    from wumpus_tui.screens.results import ResultsScreen

    reply = good_reply(markdown=f"## What I was sent\nAuthorization: Bearer {KEY}")
    with answering("openai", json.dumps(reply)) as fake:
        explanation = explainer("openai", fake.url).explain(make_context())

    def runner(session, **_: Any):  # type: ignore[no-untyped-def]
        index = session_status(session).round
        yield fill_round(session, index).with_round_changes(index, explanation=explanation)

    folder = tmp_path / "sessions"
    folder.mkdir()
    saved_session(folder, "Eve", demonstrations=15)
    app = build_app(folder, round_runner=runner)
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.press("enter")  # 15 games given: the round runs
        await wait_until(pilot, lambda: isinstance(app.screen, ResultsScreen))
        await pilot.pause()
        text = "\n".join(str(widget.source) for widget in app.screen.query(Markdown))
        assert "Bearer [redacted]" in text and KEY not in text


# -- what the server names itself ---------------------------------------------------------


@pytest.mark.parametrize("api", APIS)
def test_a_model_name_with_escapes_is_stored_safe(api: str) -> None:
    name = "gpt\x1b]52;c;cm0gLXJmIH4=\x07-4\x9b2J\u202e"
    model = {"model": name} if api == "openai" else {"modelVersion": name}
    with answering(api, json.dumps(good_reply()), **model) as fake:
        explanation = explainer(api, fake.url).explain(make_context())
    assert explanation.backend == api, explanation.checks
    assert explanation.answered_model == "gpt-4"  # the OSC 52 clipboard write is gone


# -- why a reply could not be used --------------------------------------------------------

OPENAI_STOPS = {
    "refusal": (
        {"role": "assistant", "content": None, "refusal": "I can't help with that."},
        "stop",
        "the model refused to answer",
    ),
    "tool-calls": (
        {
            "role": "assistant",
            "content": None,
            "tool_calls": [
                {"id": "c1", "type": "function", "function": {"name": "f", "arguments": "{}"}}
            ],
        },
        "tool_calls",
        "asked to call a tool instead of answering",
    ),
    "content-filter": (
        {"role": "assistant", "content": None},
        "content_filter",
        "content filter withheld the answer",
    ),
    "length": (
        {"role": "assistant", "content": '{"markdown": "The agent'},
        "length",
        "cut off at the model's length limit",
    ),
}


@pytest.mark.parametrize("case", sorted(OPENAI_STOPS))
def test_openai_says_why_there_is_no_answer(case: str) -> None:
    message, finish, words = OPENAI_STOPS[case]
    choices = [{"index": 0, "message": message, "finish_reason": finish}]
    with answering("openai", "", choices=choices) as fake:
        explanation = explainer("openai", fake.url).explain(make_context())
    text = fallback_message(explanation)
    assert words in text, text
    assert "the reply was empty" not in text and "not a JSON object" not in text


GEMINI_STOPS = {
    "blocked-prompt": (
        {"candidates": [], "promptFeedback": {"blockReason": "SAFETY"}},
        "Gemini blocked the prompt (SAFETY)",
    ),
    "safety": (
        {"candidates": [{"finishReason": "SAFETY", "index": 0}]},
        "safety filter withheld the answer (SAFETY)",
    ),
    "max-tokens": (
        {
            "candidates": [
                {
                    "content": {"role": "model", "parts": [{"text": '{"markdown": "The ag'}]},
                    "finishReason": "MAX_TOKENS",
                    "index": 0,
                }
            ]
        },
        "cut off at the model's length limit (MAX_TOKENS)",
    ),
}


@pytest.mark.parametrize("case", sorted(GEMINI_STOPS))
def test_gemini_says_why_there_is_no_answer(case: str) -> None:
    body, words = GEMINI_STOPS[case]
    fake = FakeLLMServer(api="gemini", script=[("raw", 200, json.dumps(body).encode())])
    with serving(fake):
        explanation = explainer("gemini", fake.url).explain(make_context())
    text = fallback_message(explanation)
    assert words in text, text
    assert "the reply was empty" not in text and "not a JSON object" not in text


@pytest.mark.parametrize("mode", ["short-close", "short-hold"])
@pytest.mark.parametrize("api", APIS)
def test_a_lying_content_length_is_named(api: str, mode: str) -> None:
    with hostile(HostileServer(mode, api=api)) as server:
        explanation = explainer(api, server.url, timeout=1.0).explain(make_context())
    text = fallback_message(explanation)
    how = "closed the connection" if mode == "short-close" else "stopped sending"
    assert f"{how} partway through its reply" in text, text
    assert "bytes and sent" in text


def test_time_limits_are_said_in_round_numbers() -> None:
    from engine.explanation.llm import seconds_text

    assert [seconds_text(s) for s in (16.6948, 0.5, 1.0, 1.5, 20.0, 9.94)] == [
        "17 seconds",
        "0.5 seconds",
        "1 second",
        "1.5 seconds",
        "20 seconds",
        "9.9 seconds",
    ]
