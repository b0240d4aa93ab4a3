"""An LLM explainer that cannot answer is never passed off as one that did (CLI review)."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from wumpus_tui.cli import main

EXAMPLES = Path(__file__).resolve().parents[2] / "sessions"


@pytest.fixture
def no_llm(monkeypatch: pytest.MonkeyPatch) -> None:
    """No keys, an OpenAI-compatible address where nothing listens, short time limits."""
    for name in ("GEMINI_API_KEY", "GOOGLE_API_KEY", "OPENAI_API_KEY", "WUMPUS_TUI_EXPLAINER"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setenv("WUMPUS_TUI_OPENAI_BASE_URL", "http://127.0.0.1:9/v1")
    monkeypatch.setenv("WUMPUS_TUI_LLM_TIMEOUT", "1")


@pytest.mark.usefixtures("no_llm")
def test_gemini_without_a_key_is_refused_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["experiment", "--explainer", "gemini", "--slip", "0", "--rounds", "0"]) == 2
    assert "needs a key: set GEMINI_API_KEY" in capsys.readouterr().err
    shutil.copy(EXAMPLES / "example-two-rounds.json", tmp_path)
    argv = ["consistency", "example-two-rounds", "--explainer", "gemini", "--runs", "2"]
    assert main([*argv, "--sessions-dir", str(tmp_path)]) == 2
    # Without explanations (condition none) no key is needed.
    argv = ["experiment", "--explainer", "gemini", "--condition", "none", "--slip", "0"]
    assert main([*argv, "--rounds", "0", "--episodes", "10"]) == 0


@pytest.mark.usefixtures("no_llm")
def test_consistency_of_an_explainer_that_never_answered_fails(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    shutil.copy(EXAMPLES / "example-two-rounds.json", tmp_path)
    argv = ["consistency", "example-two-rounds", "--explainer", "openai", "--runs", "2"]
    assert main([*argv, "--sessions-dir", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert "the openai explainer never answered" in err and "measure nothing" in err


@pytest.mark.usefixtures("no_llm")
def test_experiment_says_when_explanations_fell_back(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["experiment", "--explainer", "openai", "--slip", "0", "--rounds", "0"]
    assert main([*argv, "--episodes", "10"]) == 0
    captured = capsys.readouterr()
    assert "1 of 1 explanations came from the offline fallback" in captured.err
    assert "explainer openai (with offline fallbacks)" in captured.out


def test_the_app_the_cli_and_the_experiment_decide_the_explainer_alike(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Issue 15: one place decides (`resolve_explainer_settings`); the app no longer fails
    on a malformed WUMPUS_TUI_EXPLAINER that the session's own backend overrides."""
    from engine.loop.experiment import _explainer
    from engine.session import Session
    from wumpus_tui.cli_support import explainer_settings
    from wumpus_tui.pipeline import round_sends_data_away, session_explainer_settings

    monkeypatch.setenv("WUMPUS_TUI_EXPLAINER", "bogus")
    monkeypatch.setenv("WUMPUS_TUI_OPENAI_MODEL", "qwen")
    session = Session(id="s-1", name="s", explainer="openai")
    cli = explainer_settings("openai")
    assert session_explainer_settings(session, None) == cli
    assert (cli.explainer, cli.openai_model) == ("openai", "qwen")
    assert _explainer("openai").settings == cli
    assert round_sends_data_away(session, None)
    monkeypatch.setenv("WUMPUS_TUI_LLM_TIMEOUT", "soon")  # a bad variable fails all alike
    for decide in (
        lambda: explainer_settings("openai"),
        lambda: session_explainer_settings(session, None),
        lambda: _explainer("openai"),
    ):
        with pytest.raises(ValueError, match="WUMPUS_TUI_LLM_TIMEOUT"):
            decide()
