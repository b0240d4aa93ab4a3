"""Issue 12, hostile explainer servers on 127.0.0.1: slow drip, endless chunked reply, gzip
bomb, a 5 MB reply, a reply of "```json" and 100,000 newlines, a cancel mid-request.

Every round must end with the offline explanation and a plain check message, within the
explanation's time budget (here 3 s; the assertion allows five times that: it proves a
bound, it measures nothing; `benchmarks/bench_hostile.py` measures), and a cancel must stop a
request at once.
"""

from __future__ import annotations

import dataclasses
import json
import threading
import time

import pytest

from engine.errors import Cancelled
from engine.explanation import ExplainerSettings, make_explainer
from engine.explanation.types import Explanation
from tests.engine.explanation.explanation_helpers import make_context
from tests.hostile.hostile_server import HostileServer, gzip_bomb, hostile

BUDGET = 3.0
APIS = ("openai", "gemini")


def explainer(api: str, url: str, timeout: float = 1.5, budget: float = BUDGET):
    """An explainer for `api` at `url` with a short timeout and budget."""
    env = {
        "WUMPUS_TUI_EXPLAINER": api,
        "GEMINI_API_KEY": "test-key-123456789",
        "WUMPUS_TUI_GEMINI_BASE_URL": url,
        "WUMPUS_TUI_OPENAI_BASE_URL": f"{url}/v1",
        "WUMPUS_TUI_LLM_TIMEOUT": str(timeout),
    }
    settings = ExplainerSettings.from_env(env)
    return make_explainer(dataclasses.replace(settings, backoff=0.05, total_budget=budget))


def fallback_message(explanation: Explanation) -> str:
    """The check saying why the offline text is shown (the round fell back)."""
    assert explanation.backend == "offline" and explanation.fallback_from is not None
    found = [c for c in explanation.checks if c.kind in ("error", "malformed")]
    assert found, explanation.checks
    return found[0].message


def timed(api: str, server: HostileServer) -> tuple[float, str]:
    with hostile(server):
        start = time.monotonic()
        explanation = explainer(api, server.url).explain(make_context())
        held = time.monotonic() - start
    return held, fallback_message(explanation)


@pytest.mark.parametrize("api", APIS)
def test_a_slow_drip_is_cut_at_the_deadline(api: str) -> None:
    held, message = timed(api, HostileServer("drip", api=api, interval=0.2))
    assert "did not finish" in message or "did not answer" in message, message
    assert held < 5 * BUDGET, held  # was: one byte every 5 s held a request for 198 s


@pytest.mark.parametrize("api", APIS)
def test_an_endless_chunked_reply_is_cut(api: str) -> None:
    held, message = timed(api, HostileServer("chunked", api=api, interval=0.01))
    assert "larger than 256 KB" in message or "did not finish" in message, message
    assert held < 5 * BUDGET, held


@pytest.mark.parametrize("api", APIS)
def test_a_gzip_bomb_is_not_decoded_past_the_cap(api: str) -> None:
    bomb = gzip_bomb(64 * 1024 * 1024)  # 64 MB of zeros in a few KB
    _, message = timed(api, HostileServer("bomb", api=api, bomb=bomb))
    assert "larger than 256 KB" in message, message


@pytest.mark.parametrize("api", APIS)
def test_a_huge_reply_is_refused(api: str) -> None:
    _, message = timed(api, HostileServer("flood", api=api, size=5 * 1024 * 1024))
    assert "larger than 256 KB" in message, message


@pytest.mark.parametrize("api", APIS)
def test_a_fence_and_100k_newlines_is_read_at_once(api: str) -> None:
    _, message = timed(api, HostileServer("reply", api=api, text="```json" + "\n" * 100_000))
    assert "could not be used" in message, message


@pytest.mark.parametrize("api", APIS)
def test_cancel_stops_a_request_that_is_still_dripping(api: str) -> None:
    stop = threading.Event()
    with hostile(HostileServer("drip", api=api, interval=0.2)) as server:
        ask = explainer(api, server.url, timeout=20, budget=60)
        threading.Timer(0.5, stop.set).start()
        start = time.monotonic()
        with pytest.raises(Cancelled):
            ask.explain(make_context(), should_stop=stop.is_set)
        assert time.monotonic() - start < 10  # was: cancel did nothing for minutes


def test_the_bounded_transport_still_goes_through_the_environments_proxy(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # A client given a transport stops reading HTTP_PROXY; ours reads it as httpx would.
    from tests.engine.explanation.explanation_helpers import good_reply

    reply = json.dumps(good_reply())
    with hostile(HostileServer("reply", api="openai", text=reply)) as proxy:
        for name in ("NO_PROXY", "no_proxy"):
            monkeypatch.delenv(name, raising=False)
        monkeypatch.setenv("HTTP_PROXY", proxy.url)
        explanation = explainer("openai", "http://llm.invalid").explain(make_context())
    assert explanation.backend == "openai", explanation.checks
    assert proxy.connections == 1
