"""The real google-genai and openai clients, end to end against a fake server on 127.0.0.1.

Each scenario of DESIGN §8's failure list (429 then success, 500 always, no answer, non-JSON,
JSON without the structured part, a dropped connection) ends in an explanation, never a crash.
"""

from __future__ import annotations

import dataclasses
import json
import logging

import pytest
from explanation_helpers import NAMES, FakeLLMServer, good_reply

from engine.explanation import ExplainerSettings, make_explainer
from engine.explanation.context import ExplanationContext
from engine.explanation.types import Explanation

KEY = "test-key-5ecret-0123456789"
BOTH = pytest.mark.parametrize("llm_server", ["gemini", "openai"], indirect=True)


def explainer_for(server: FakeLLMServer, *, timeout: str = "0.5"):
    """The explainer for `server`'s API, configured only through the environment."""
    if server.api == "gemini":
        env = {
            "WUMPUS_TUI_EXPLAINER": "gemini",
            "GEMINI_API_KEY": KEY,
            "WUMPUS_TUI_GEMINI_BASE_URL": server.url,
            "WUMPUS_TUI_LLM_TIMEOUT": timeout,
        }
    else:
        env = {
            "WUMPUS_TUI_EXPLAINER": "openai",
            "OPENAI_API_KEY": KEY,
            "WUMPUS_TUI_OPENAI_BASE_URL": server.url + "/v1",
            "WUMPUS_TUI_OPENAI_MODEL": "test-model",
            "WUMPUS_TUI_LLM_TIMEOUT": timeout,
        }
    # A short first backoff keeps the suite fast; the policy itself is unchanged.
    settings = dataclasses.replace(ExplainerSettings.from_env(env), backoff=0.05)
    return make_explainer(settings)


def assert_no_key_anywhere(explanation: Explanation, caplog: pytest.LogCaptureFixture) -> None:
    """The key is in no message, no markdown and no log line."""
    assert KEY not in explanation.model_dump_json()
    assert KEY not in caplog.text


def assert_fallback(explanation: Explanation, backend: str, kind: str) -> str:
    """The offline text replaced `backend`'s reply, with one check of `kind`; its message."""
    assert explanation.backend == "offline"
    assert explanation.fallback_from == backend
    found = [c for c in explanation.checks if c.kind == kind]
    assert len(found) == 1, explanation.checks
    assert "built-in explanation" in found[0].message
    return found[0].message


@BOTH
def test_request_carries_prompt_and_key_only_in_header(
    llm_server: FakeLLMServer, context: ExplanationContext, caplog: pytest.LogCaptureFixture
) -> None:
    caplog.set_level(logging.DEBUG)
    llm_server.script = [("reply", json.dumps(good_reply()))]
    explanation = explainer_for(llm_server).explain(context)

    assert len(llm_server.requests) == 1
    sent = llm_server.requests[0]
    body = sent.body.decode()
    for name in NAMES:
        assert name in body
    assert "-0.8100" in body and "0.3500" in body  # rho of the table
    assert "31.2%" in body  # win rate
    assert "The ice is slippery" in body  # the manual
    assert "DIRECTION RULE" in body
    headers = {k.lower(): v for k, v in sent.headers.items()}
    if llm_server.api == "gemini":
        assert sent.path.endswith("/models/gemini-2.5-flash:generateContent")
        assert headers["x-goog-api-key"] == KEY
        request = json.loads(body)
        config = request["generationConfig"]
        assert config["responseMimeType"] == "application/json"
        assert "responseSchema" in config
        others = {k: v for k, v in headers.items() if k != "x-goog-api-key"}
    else:
        assert sent.path == "/v1/chat/completions"
        assert headers["authorization"] == f"Bearer {KEY}"
        assert json.loads(body)["response_format"]["type"] == "json_schema"  # issue 14
        others = {k: v for k, v in headers.items() if k != "authorization"}
    assert KEY not in sent.path and KEY not in body and KEY not in json.dumps(others)

    assert explanation.backend == llm_server.api
    assert explanation.fallback_from is None
    assert explanation.effects["distance_to_monster"] == "falls"
    assert explanation.recommendations[0].change == "farther"
    assert explanation.importance == tuple(reversed(NAMES))
    assert explanation.checks == ()
    assert_no_key_anywhere(explanation, caplog)


@BOTH
def test_fenced_reply_is_accepted(llm_server: FakeLLMServer, context: ExplanationContext) -> None:
    llm_server.script = [("reply", "Here it is:\n```json\n" + json.dumps(good_reply()) + "\n```")]
    explanation = explainer_for(llm_server).explain(context)
    assert explanation.backend == llm_server.api and explanation.fallback_from is None


@BOTH
@pytest.mark.parametrize("retry_after", ["0", "1"])
def test_429_then_success_after_one_retry(
    llm_server: FakeLLMServer, context: ExplanationContext, retry_after: str
) -> None:
    llm_server.script = [
        ("status", 429, {"Retry-After": retry_after}),
        ("reply", json.dumps(good_reply())),
    ]
    explanation = explainer_for(llm_server).explain(context)
    assert len(llm_server.requests) == 2
    assert explanation.backend == llm_server.api and explanation.fallback_from is None


@BOTH
def test_500_always_falls_back_after_two_retries(
    llm_server: FakeLLMServer, context: ExplanationContext, caplog: pytest.LogCaptureFixture
) -> None:
    llm_server.script = [("status", 500)]
    explanation = explainer_for(llm_server).explain(context)
    assert len(llm_server.requests) == 3  # the first request and at most 2 retries
    message = assert_fallback(explanation, llm_server.api, "error")
    assert "HTTP 500" in message and "problem on its side" in message
    assert_no_key_anywhere(explanation, caplog)


@BOTH
def test_refused_key_is_not_retried(llm_server: FakeLLMServer, context: ExplanationContext) -> None:
    llm_server.script = [("status", 401)]
    explanation = explainer_for(llm_server).explain(context)
    assert len(llm_server.requests) == 1
    message = assert_fallback(explanation, llm_server.api, "error")
    assert "refused the key" in message


@BOTH
def test_no_answer_within_timeout_falls_back(
    llm_server: FakeLLMServer, context: ExplanationContext, caplog: pytest.LogCaptureFixture
) -> None:
    llm_server.script = [("hang",)]
    explanation = explainer_for(llm_server, timeout="0.3").explain(context)
    message = assert_fallback(explanation, llm_server.api, "error")
    assert "did not answer within 0.3 seconds" in message
    assert_no_key_anywhere(explanation, caplog)


@BOTH
def test_non_json_text_is_malformed(llm_server: FakeLLMServer, context: ExplanationContext) -> None:
    llm_server.script = [("reply", "The agent likes the goal. Keep going!")]
    explanation = explainer_for(llm_server).explain(context)
    assert len(llm_server.requests) == 1
    message = assert_fallback(explanation, llm_server.api, "malformed")
    assert "not a JSON object" in message


@BOTH
def test_json_without_structured_part_is_malformed(
    llm_server: FakeLLMServer, context: ExplanationContext
) -> None:
    llm_server.script = [("reply", json.dumps({"markdown": "Nice agent."}))]
    explanation = explainer_for(llm_server).explain(context)
    message = assert_fallback(explanation, llm_server.api, "malformed")
    assert "effects" in message


@BOTH
def test_dropped_connection_falls_back(
    llm_server: FakeLLMServer, context: ExplanationContext, caplog: pytest.LogCaptureFixture
) -> None:
    llm_server.script = [("drop",)]
    explanation = explainer_for(llm_server).explain(context)
    message = assert_fallback(explanation, llm_server.api, "error")
    assert "Could not reach" in message
    assert_no_key_anywhere(explanation, caplog)


@BOTH
def test_reply_with_contradiction_keeps_text_and_flags_it(
    llm_server: FakeLLMServer, context: ExplanationContext
) -> None:
    effects = dict(good_reply()["effects"], distance_to_goal="rises")
    llm_server.script = [("reply", json.dumps(good_reply(effects=effects)))]
    explanation = explainer_for(llm_server).explain(context)
    assert explanation.backend == llm_server.api
    assert [c.kind for c in explanation.checks] == ["contradiction"]
    assert explanation.checks[0].feature == "distance_to_goal"


def test_gemini_without_key_falls_back_without_a_request(context: ExplanationContext) -> None:
    settings = ExplainerSettings.from_env({"WUMPUS_TUI_EXPLAINER": "gemini"})
    explanation = make_explainer(settings).explain(context)
    message = assert_fallback(explanation, "gemini", "error")
    assert "GEMINI_API_KEY" in message


def test_unreachable_server_falls_back(context: ExplanationContext) -> None:
    import socket

    with socket.socket() as probe:  # a port nobody listens on
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    env = {
        "WUMPUS_TUI_EXPLAINER": "openai",
        "WUMPUS_TUI_OPENAI_BASE_URL": f"http://127.0.0.1:{port}/v1",
        "WUMPUS_TUI_LLM_TIMEOUT": "0.5",
    }
    settings = dataclasses.replace(ExplainerSettings.from_env(env), backoff=0.01)
    explanation = make_explainer(settings).explain(context)
    assert "Could not reach" in assert_fallback(explanation, "openai", "error")


@BOTH
def test_api_reply_without_an_answer_is_malformed(
    llm_server: FakeLLMServer, context: ExplanationContext
) -> None:
    body = b'{"candidates": []}' if llm_server.api == "gemini" else b'{"id": "x", "choices": []}'
    llm_server.script = [("raw", 200, body)]
    explanation = explainer_for(llm_server).explain(context)
    assert_fallback(explanation, llm_server.api, "malformed")


@BOTH
def test_consistency_names_the_llm_even_when_it_falls_back(
    llm_server: FakeLLMServer, context: ExplanationContext
) -> None:
    from engine.explanation import measure_consistency

    llm_server.script = [("reply", json.dumps(good_reply())), ("reply", "not json")]
    result = measure_consistency(explainer_for(llm_server), context, runs=2)
    assert result.backend == llm_server.api and result.fallbacks == 1
    assert result.model != "offline-rules-1"
