"""Structured output on OpenAI-compatible servers (issue 14, DESIGN §8): the real openai SDK
against a loopback server that records `response_format`; refusals step down to
`json_object`, then free text; one reply model builds both APIs' schemas and reads every
reply; the sampling sent and the model that answered are recorded."""

from __future__ import annotations

import dataclasses
import json
from typing import Any

import jsonschema
import pytest
from explanation_helpers import NAMES, FakeLLMServer, good_reply

from engine.explanation import ExplainerSettings, make_explainer
from engine.explanation.context import ExplanationContext
from engine.explanation.reply import MalformedReply, parse_reply, response_schema
from engine.explanation.structured import (
    gemini_response_schema,
    openai_response_format,
    reply_json_schema,
)

OPENAI = pytest.mark.parametrize("llm_server", ["openai"], indirect=True)


def openai_explainer(server: FakeLLMServer, **env: str):
    environ = {
        "WUMPUS_TUI_EXPLAINER": "openai",
        "WUMPUS_TUI_OPENAI_BASE_URL": server.url + "/v1",
        "WUMPUS_TUI_OPENAI_MODEL": "test-model",
        "WUMPUS_TUI_LLM_TIMEOUT": "2",
        **env,
    }
    return make_explainer(dataclasses.replace(ExplainerSettings.from_env(environ), backoff=0.05))


def sent_formats(server: FakeLLMServer) -> list[Any]:
    """The `response_format` of every request the server saw (None: none sent)."""
    return [json.loads(r.body).get("response_format") for r in server.requests]


def completion(content: str, model: str) -> bytes:
    """A Chat Completions body answered by `model`."""
    return json.dumps(
        {
            "id": "chatcmpl-2",
            "object": "chat.completion",
            "created": 0,
            "model": model,
            "choices": [
                {
                    "index": 0,
                    "message": {"role": "assistant", "content": content},
                    "finish_reason": "stop",
                }
            ],
        }
    ).encode()


def _objects(node: Any):
    if isinstance(node, dict):
        if node.get("type") == "object":
            yield node
        for value in node.values():
            yield from _objects(value)
    elif isinstance(node, list):
        for item in node:
            yield from _objects(item)


@OPENAI
def test_the_reply_is_asked_for_as_a_strict_json_schema(
    llm_server: FakeLLMServer, context: ExplanationContext
) -> None:
    llm_server.script = [("raw", 200, completion(json.dumps(good_reply()), "test-model:7b-q4"))]
    explainer = openai_explainer(
        llm_server, WUMPUS_TUI_LLM_TEMPERATURE="0.3", WUMPUS_TUI_LLM_SEED="7"
    )
    explanation = explainer.explain(context)

    (sent,) = sent_formats(llm_server)
    assert sent["type"] == "json_schema"
    assert sent["json_schema"]["strict"] is True
    assert sent["json_schema"]["name"] == "explanation_reply"
    schema = sent["json_schema"]["schema"]
    assert sent == openai_response_format(NAMES)
    jsonschema.Draft202012Validator.check_schema(schema)
    jsonschema.validate(good_reply(), schema)  # what the prompt asks for, the schema allows
    for node in _objects(schema):  # strict mode: every key required, no other keys
        assert node["additionalProperties"] is False
        assert node["required"] == list(node["properties"])
    assert schema["properties"]["recommendations"]["items"]["properties"]["feature"]["enum"] == (
        list(NAMES)
    )
    body = json.loads(llm_server.requests[0].body)
    assert (body["temperature"], body["seed"]) == (0.3, 7)

    assert explanation.backend == "openai" and explanation.fallback_from is None
    assert explanation.model == "test-model"
    assert explanation.answered_model == "test-model:7b-q4"
    assert (explanation.temperature, explanation.sampling_seed) == (0.3, 7)
    assert explanation.response_format == "json_schema"


@OPENAI
def test_nothing_is_sent_for_sampling_unless_set(
    llm_server: FakeLLMServer, context: ExplanationContext
) -> None:
    llm_server.script = [("reply", json.dumps(good_reply()))]
    explanation = openai_explainer(llm_server).explain(context)
    body = json.loads(llm_server.requests[0].body)
    assert "temperature" not in body and "seed" not in body
    assert explanation.temperature is None and explanation.sampling_seed is None
    assert explanation.answered_model == "test-model"


@OPENAI
def test_a_refused_schema_falls_back_to_json_object_and_is_remembered(
    llm_server: FakeLLMServer, context: ExplanationContext
) -> None:
    llm_server.script = [("status", 400), ("reply", json.dumps(good_reply()))]
    explainer = openai_explainer(llm_server)
    explanation = explainer.explain(context)
    assert [f and f["type"] for f in sent_formats(llm_server)] == ["json_schema", "json_object"]
    assert explanation.fallback_from is None and explanation.response_format == "json_object"
    explainer.explain(context)  # the next explanation starts where the server said yes
    assert sent_formats(llm_server)[2] == {"type": "json_object"}


@OPENAI
def test_a_server_refusing_both_gets_free_text_read_by_the_same_model(
    llm_server: FakeLLMServer, context: ExplanationContext
) -> None:
    prose = "Here you are:\n```json\n" + json.dumps(good_reply()) + "\n```\nHope it helps."
    llm_server.script = [("status", 422), ("status", 400), ("reply", prose)]
    explanation = openai_explainer(llm_server).explain(context)
    assert [f and f["type"] for f in sent_formats(llm_server)] == [
        "json_schema",
        "json_object",
        None,
    ]
    assert explanation.backend == "openai" and explanation.response_format == "text"
    assert explanation.effects["distance_to_monster"] == "falls"


@OPENAI
def test_a_request_refused_in_every_form_falls_back_offline(
    llm_server: FakeLLMServer, context: ExplanationContext
) -> None:
    llm_server.script = [("status", 400)]
    explanation = openai_explainer(llm_server).explain(context)
    assert len(llm_server.requests) == 3  # schema, object, text: no retry of a 400
    assert explanation.fallback_from == "openai"
    (error,) = [c for c in explanation.checks if c.kind == "error"]
    assert "HTTP 400" in error.message


@OPENAI
def test_a_missing_model_gets_an_ollama_pull_hint(
    llm_server: FakeLLMServer, context: ExplanationContext
) -> None:
    llm_server.script = [("status", 404)]
    explanation = openai_explainer(llm_server).explain(context)
    assert len(llm_server.requests) == 1  # a 404 is not a refused format
    (error,) = [c for c in explanation.checks if c.kind == "error"]
    assert "HTTP 404" in error.message and "ollama pull test-model" in error.message


def test_gemini_and_openai_schemas_come_from_one_model() -> None:
    gemini = gemini_response_schema(NAMES)
    assert response_schema(NAMES) == gemini  # what the Gemini backend sends
    strict = reply_json_schema(NAMES)
    assert list(gemini["properties"]) == list(strict["properties"])
    assert gemini["property_ordering"] == list(strict["properties"])
    for part in ("effects", "assessments"):
        for name in NAMES:
            assert (
                gemini["properties"][part]["properties"][name]["enum"]
                == strict["properties"][part]["properties"][name]["enum"]
            )
    assert gemini["required"] == ["markdown", "effects", "assessments", "recommendations"]
    assert "additionalProperties" not in json.dumps(gemini)


@pytest.mark.parametrize("llm_server", ["gemini"], indirect=True)
def test_gemini_records_how_it_was_asked(
    llm_server: FakeLLMServer, context: ExplanationContext
) -> None:
    llm_server.script = [("reply", json.dumps(good_reply()))]
    env = {
        "WUMPUS_TUI_EXPLAINER": "gemini",
        "GEMINI_API_KEY": "k-0123456789",
        "WUMPUS_TUI_GEMINI_BASE_URL": llm_server.url,
        "WUMPUS_TUI_LLM_TEMPERATURE": "0.5",
    }
    explanation = make_explainer(ExplainerSettings.from_env(env)).explain(context)
    config = json.loads(llm_server.requests[0].body)["generationConfig"]
    assert config["temperature"] == 0.5
    assert explanation.response_format == "response_schema" and explanation.temperature == 0.5


def test_the_model_reads_strict_and_loose_replies_alike() -> None:
    strict = parse_reply(json.dumps(good_reply()), backend="openai", model="m", feature_names=NAMES)
    loose_reply = good_reply(
        effects={**good_reply()["effects"], "distance_to_goal": " Falls", "unknown": "rises"}
    )
    loose = parse_reply(
        "Sure! " + json.dumps(loose_reply), backend="openai", model="m", feature_names=NAMES
    )
    assert loose.effects == strict.effects
    for broken, reason in [
        ({"effects": good_reply()["effects"], "recommendations": []}, "markdown"),
        ({"markdown": "x", "recommendations": []}, "effects"),
        ({"markdown": "x", "effects": good_reply()["effects"]}, "recommendations"),
    ]:
        with pytest.raises(MalformedReply, match=reason):
            parse_reply(json.dumps(broken), backend="openai", model="m", feature_names=NAMES)


def test_bad_sampling_settings_name_the_variable() -> None:
    with pytest.raises(ValueError, match="WUMPUS_TUI_LLM_TEMPERATURE must be a number"):
        ExplainerSettings.from_env({"WUMPUS_TUI_LLM_TEMPERATURE": "warm"})
    with pytest.raises(ValueError, match="WUMPUS_TUI_LLM_SEED must be a whole number"):
        ExplainerSettings.from_env({"WUMPUS_TUI_LLM_SEED": "1.5"})
    with pytest.raises(ValueError, match="temperature must be in"):
        ExplainerSettings.from_env({"WUMPUS_TUI_LLM_TEMPERATURE": "9"})
