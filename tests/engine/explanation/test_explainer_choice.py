"""One place decides the explainer (issue 15): `resolve_explainer_settings`.

The app (a session's backend), the CLI (`--explainer`) and the experiment used to decide in
three places, and only the app's raised on a malformed WUMPUS_TUI_EXPLAINER that its own
choice overrode.
"""

from __future__ import annotations

import dataclasses

import pytest

from engine.explanation import ApiKey, ExplainerSettings, resolve_explainer_settings


def test_without_a_choice_the_environment_decides() -> None:
    assert resolve_explainer_settings(None, {}).explainer == "offline"
    chosen = resolve_explainer_settings(None, {"WUMPUS_TUI_EXPLAINER": "OpenAI"})
    assert chosen.explainer == "openai"


def test_a_choice_wins_over_the_environment_even_a_malformed_one() -> None:
    environ = {"WUMPUS_TUI_EXPLAINER": "bogus", "WUMPUS_TUI_OPENAI_MODEL": "qwen"}
    chosen = resolve_explainer_settings("openai", environ)
    assert (chosen.explainer, chosen.openai_model) == ("openai", "qwen")
    with pytest.raises(ValueError, match="WUMPUS_TUI_EXPLAINER must be one of"):
        resolve_explainer_settings(None, environ)


def test_a_choice_goes_on_top_of_given_settings_and_keeps_their_keys() -> None:
    base = ExplainerSettings(explainer="openai", gemini_api_key=ApiKey("k"), timeout=3.0)
    chosen = resolve_explainer_settings("gemini", {"WUMPUS_TUI_LLM_TIMEOUT": "x"}, base=base)
    assert chosen == dataclasses.replace(base, explainer="gemini")
    assert resolve_explainer_settings(None, base=base) is base
    assert resolve_explainer_settings("openai", base=base) is base


@pytest.mark.parametrize("choice", ["bogus", "", "Gemini"])
def test_a_choice_that_is_no_backend_is_a_clear_value_error(choice: str) -> None:
    with pytest.raises(ValueError, match="the explainer must be one of offline, gemini, openai"):
        resolve_explainer_settings(choice, {})


def test_a_bad_variable_is_a_value_error_naming_it_whatever_the_choice() -> None:
    for choice in (None, "offline", "gemini"):
        with pytest.raises(ValueError, match="WUMPUS_TUI_LLM_TIMEOUT"):
            resolve_explainer_settings(choice, {"WUMPUS_TUI_LLM_TIMEOUT": "soon"})


def test_missing_key_names_what_to_set() -> None:
    assert ExplainerSettings(explainer="gemini").missing_key == (
        "the gemini explainer needs a key: set GEMINI_API_KEY or GOOGLE_API_KEY"
    )
    assert ExplainerSettings(explainer="gemini", gemini_api_key=ApiKey("k")).missing_key is None
    assert ExplainerSettings(explainer="openai").missing_key is None  # a local server needs none
    assert ExplainerSettings().missing_key is None
