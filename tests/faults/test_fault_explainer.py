"""Issue 7, explainer endpoints that misbehave, through the real round pipeline.

A local HTTP server (127.0.0.1 only) answers like the Gemini or OpenAI API but fails on
purpose: 500, 429 with Retry-After, non-JSON, JSON without the structured part, no answer
(WUMPUS_TUI_LLM_TIMEOUT small), a dropped connection, an error that echoes the key. Every round
must complete with the offline explanation and a check message, and the fake key must appear
in no file, log record, output or error text.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest
from fault_helpers import SECRET

from engine.explanation import ExplainerSettings, make_explainer, offline_explanation
from engine.loop.pipeline import RoundOptions, explanation_context, run_round
from engine.session import Session, SessionStore, WorldSettings
from engine.simulation import simulate_demonstrations
from tests.engine.explanation.explanation_helpers import FakeLLMServer, good_reply, serving

FAULTS: dict[str, tuple[Any, ...]] = {
    "500": ("status", 500),
    "429-retry-after": ("status", 429, {"Retry-After": "0.2"}),
    "not-json": ("raw", 200, b"<html>502 Bad Gateway</html>"),
    "no-structured-part": ("reply", json.dumps({"markdown": "Looks fine to me."})),
    "prose-only": ("reply", "I think the agent is doing great!"),
    "empty-candidates": ("raw", 200, b'{"candidates": [], "choices": []}'),
    "hang": ("hang",),
    "drop": ("drop",),
    "key-in-error": ("raw", 401, json.dumps({"error": {"message": f"bad key {SECRET}"}}).encode()),
}
APIS = ("gemini", "openai")


@contextmanager
def fake_server(api: str, action: tuple[Any, ...]) -> Iterator[FakeLLMServer]:
    """A scripted fake LLM server on 127.0.0.1 answering every request with `action`."""
    fake = FakeLLMServer(api=api, script=[action])
    with serving(fake):
        yield fake


def settings_for(api: str, url: str) -> ExplainerSettings:
    """Explainer settings read from an environment holding the fake key (fast backoff)."""
    env = {
        "WUMPUS_TUI_EXPLAINER": api,
        "GEMINI_API_KEY": SECRET,
        "OPENAI_API_KEY": SECRET,
        "WUMPUS_TUI_GEMINI_BASE_URL": url,
        "WUMPUS_TUI_OPENAI_BASE_URL": f"{url}/v1",
        "WUMPUS_TUI_LLM_TIMEOUT": "0.5",
    }
    return replace(ExplainerSettings.from_env(env), backoff=0.01)


@pytest.fixture(autouse=True)
def _fake_key_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    """The fake key in the environment (as a user would have it); no proxies."""
    for name in ("HTTP_PROXY", "HTTPS_PROXY", "ALL_PROXY", "http_proxy", "https_proxy"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.delenv("all_proxy", raising=False)
    monkeypatch.setenv("GEMINI_API_KEY", SECRET)
    monkeypatch.setenv("OPENAI_API_KEY", SECRET)


OPTIONS = RoundOptions(episodes=50)


@pytest.fixture(scope="module")
def attributed() -> Session:
    """A round trained, evaluated and attributed (condition 'explained'; not yet explained)."""
    from engine.irl import IRLSettings

    store = SessionStore(Path("/nonexistent-for-ids"))
    session = store.new_session("Explainer faults", world=WorldSettings(slip=0.1))
    config = session.world.to_config()
    session = session.changed(demonstrations=simulate_demonstrations(config, "naive", 15, 3))
    fast = replace(OPTIONS, irl_settings=IRLSettings(max_iterations=40, min_iterations=5))
    shap_only = session.model_copy(update={"condition": "shap-only"})
    done = run_round(shap_only, save=lambda s: None, options=fast)
    return done.model_copy(update={"condition": "explained"}, deep=True)


def scan_for_secret(*texts: str, folders: tuple[Path, ...] = ()) -> None:
    """Fail if the fake key is in any of `texts` or any file under `folders`."""
    for text in texts:
        assert SECRET not in text
    for folder in folders:
        for path in folder.rglob("*"):
            if path.is_file():
                assert SECRET.encode() not in path.read_bytes(), path


@pytest.mark.parametrize("api", APIS)
@pytest.mark.parametrize("fault", list(FAULTS))
def test_round_completes_offline_when_the_endpoint_fails(
    attributed: Session,
    tmp_path: Path,
    caplog: pytest.LogCaptureFixture,
    capfd: pytest.CaptureFixture[str],
    api: str,
    fault: str,
) -> None:
    caplog.set_level(logging.DEBUG)
    store = SessionStore(tmp_path / "sessions")
    errors: list[str] = []
    with fake_server(api, FAULTS[fault]) as server:
        explainer = make_explainer(settings_for(api, server.url))
        try:
            done = run_round(attributed, save=store.save, options=OPTIONS, explainer=explainer)
        except Exception as error:  # pragma: no cover - reported below
            errors.append(repr(error))
            raise
    explanation = done.rounds[0].explanation
    assert explanation is not None and explanation.fallback_from == api
    assert explanation.checks[0].kind in ("error", "malformed")
    assert "built-in explanation is shown instead" in explanation.checks[0].message
    expected = offline_explanation(explanation_context(done, 0))
    assert explanation.markdown == expected.markdown
    assert done.rounds[0].stages_done[-1] == "explained"
    retried = fault in ("500", "429-retry-after", "hang", "drop")
    assert len(server.requests) == (3 if retried else 1)  # 2 retries of ours, none of the SDK
    saved = store.load(done.id)
    assert saved.rounds[0].explanation == explanation
    out, err = capfd.readouterr()
    logged = "\n".join(record.getMessage() for record in caplog.records) + caplog.text
    scan_for_secret(out, err, logged, explanation.model_dump_json(), *errors, folders=(tmp_path,))


@pytest.mark.parametrize("api", APIS)
def test_a_reply_that_echoes_the_key_is_redacted_on_disk(
    attributed: Session, tmp_path: Path, api: str
) -> None:
    reply = good_reply(markdown=f"## What each feature means\nYour key is {SECRET}.")
    store = SessionStore(tmp_path / "sessions")
    with fake_server(api, ("reply", json.dumps(reply))) as server:
        explainer = make_explainer(settings_for(api, server.url))
        done = run_round(attributed, save=store.save, options=OPTIONS, explainer=explainer)
    assert done.rounds[0].explanation.fallback_from is None  # a good reply is used
    scan_for_secret(folders=(tmp_path,))
    assert "[redacted]" in store.load(done.id).rounds[0].explanation.markdown


def test_a_full_round_against_a_failing_endpoint(tmp_path: Path) -> None:
    """Not resumed: sample → train → evaluate → attribute → explain, the endpoint down."""
    from engine.irl import IRLSettings

    store = SessionStore(tmp_path / "sessions")
    session = store.new_session("Full round", world=WorldSettings(slip=0.0))
    session = session.changed(
        demonstrations=simulate_demonstrations(session.world.to_config(), "naive", 15, 5)
    )
    fast = replace(OPTIONS, irl_settings=IRLSettings(max_iterations=30, min_iterations=5))
    with fake_server("gemini", ("status", 503)) as server:
        explainer = make_explainer(settings_for("gemini", server.url))
        done = run_round(session, save=store.save, options=fast, explainer=explainer)
    assert done.rounds[0].stages_done == [
        "sampled",
        "trained",
        "evaluated",
        "attributed",
        "explained",
    ]
    assert done.rounds[0].explanation.fallback_from == "gemini"
    scan_for_secret(folders=(tmp_path,))
