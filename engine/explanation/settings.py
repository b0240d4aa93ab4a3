"""Which explainer to use and how to reach it, read from the environment (DESIGN §8).

One frozen record, so the CLI, the TUI and the consistency test configure explainers the same
way; API keys are wrapped so that no repr, str, log line or JSON dump can show them. One
function, `resolve_explainer_settings`, decides which explainer a caller gets.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any, get_args

from engine.explanation.types import Backend

DEFAULT_GEMINI_MODEL = "gemini-2.5-flash"
DEFAULT_OPENAI_BASE_URL = "http://127.0.0.1:11434/v1"
"""A local Ollama server: data stays on the machine unless someone points this elsewhere."""
DEFAULT_OPENAI_MODEL = "llama3.2"
DEFAULT_TIMEOUT_SECONDS = 20.0
MAX_RETRIES = 2
"""Retries of ours after the first request (DESIGN §8: at most 2)."""
RETRY_AFTER_CAP_SECONDS = 10.0
TOTAL_BUDGET_SECONDS = 60.0


class ApiKey:
    """A secret that never shows itself: repr and str are masked, JSON cannot encode it.

    Why: settings get printed, logged and stored; a plain string key would leak the first time.
    """

    __slots__ = ("_value",)

    def __init__(self, value: str) -> None:
        """Wrap `value` (must be non-empty)."""
        if not value:
            raise ValueError("an API key must not be empty")
        self._value = value

    def reveal(self) -> str:
        """The key itself, for the one call that sends it to the service."""
        return self._value

    def __repr__(self) -> str:
        """Masked."""
        return "ApiKey('***')"

    __str__ = __repr__

    def __eq__(self, other: object) -> bool:
        """Keys compare by value (so settings compare), without showing it."""
        return isinstance(other, ApiKey) and other._value == self._value

    def __hash__(self) -> int:
        """Hash by value, to match equality."""
        return hash(self._value)

    def __reduce__(self) -> tuple[object, ...]:
        """Refuse pickling: a pickled key ends up in files."""
        raise TypeError("API keys are not picklable")


def _key(environ: Mapping[str, str], *names: str) -> ApiKey | None:
    """The first non-blank of the variables `names`, as an ApiKey."""
    for name in names:
        value = environ.get(name, "").strip()
        if value:
            return ApiKey(value)
    return None


def _text(environ: Mapping[str, str], name: str, default: str | None) -> str | None:
    """A non-blank variable, or `default`."""
    value = environ.get(name, "").strip()
    return value or default


@dataclass(frozen=True)
class ExplainerSettings:
    """The explainer to use, its endpoints, models, keys and time limits.

    `explainer` is `offline` unless WUMPUS_TUI_EXPLAINER says otherwise: a key alone never
    sends study data off the machine. `timeout` is seconds per request; `backoff` is the first
    retry's wait in seconds (doubled after each retry).
    """

    explainer: Backend = "offline"
    gemini_api_key: ApiKey | None = None
    gemini_model: str = DEFAULT_GEMINI_MODEL
    gemini_base_url: str | None = None
    openai_base_url: str = DEFAULT_OPENAI_BASE_URL
    openai_model: str = DEFAULT_OPENAI_MODEL
    openai_api_key: ApiKey | None = None
    timeout: float = DEFAULT_TIMEOUT_SECONDS
    max_retries: int = MAX_RETRIES
    backoff: float = 0.5
    retry_after_cap: float = RETRY_AFTER_CAP_SECONDS
    total_budget: float = TOTAL_BUDGET_SECONDS
    temperature: float | None = None
    """Sampling temperature sent to the LLM (None: the service's default, nothing sent)."""
    seed: int | None = None
    """Sampling seed sent where the API has one (OpenAI-compatible); None: nothing sent."""

    def __post_init__(self) -> None:
        """Check the bounds of DESIGN §8 (why: a wrong setting must fail at start, clearly)."""
        if self.explainer not in get_args(Backend):
            raise ValueError(
                f"explainer must be one of {', '.join(get_args(Backend))}, got {self.explainer!r}"
            )
        if not self.timeout > 0:
            raise ValueError(
                f"the LLM timeout must be a positive number of seconds, got {self.timeout}"
            )
        if not 0 <= self.max_retries <= MAX_RETRIES:
            raise ValueError(
                f"max_retries must be between 0 and {MAX_RETRIES}, got {self.max_retries}"
            )
        if self.backoff < 0 or self.retry_after_cap < 0 or not self.total_budget > 0:
            raise ValueError("backoff and retry_after_cap must be >= 0 and total_budget > 0")
        if self.temperature is not None and not 0 <= self.temperature <= 2:
            raise ValueError(f"the LLM temperature must be in [0, 2], got {self.temperature}")

    @property
    def model_name(self) -> str:
        """The model the chosen explainer uses (what the UI shows as the author)."""
        if self.explainer == "gemini":
            return self.gemini_model
        if self.explainer == "openai":
            return self.openai_model
        from engine.explanation.offline import OFFLINE_MODEL

        return OFFLINE_MODEL

    @property
    def missing_key(self) -> str | None:
        """Why the chosen explainer cannot possibly answer (Gemini without a key), or None.

        Why: such an explainer falls back to the offline text on every round; a caller that
        runs many rounds unattended (the CLI) refuses it before any work instead.
        """
        if self.explainer == "gemini" and self.gemini_api_key is None:
            return "the gemini explainer needs a key: set GEMINI_API_KEY or GOOGLE_API_KEY"
        return None

    @property
    def sends_data_away(self) -> bool:
        """True when explanations go to a service (the UI must say so while it does)."""
        return self.explainer != "offline"

    @classmethod
    def from_env(cls, environ: Mapping[str, str]) -> ExplainerSettings:
        """Read the settings from environment variables (the table in DESIGN §8).

        Pass `os.environ` in production and a plain dict in tests; unset or blank variables
        take the defaults. Bad values raise `ValueError` naming the variable.
        """
        explainer = (_text(environ, "WUMPUS_TUI_EXPLAINER", "offline") or "offline").lower()
        if explainer not in get_args(Backend):
            raise ValueError(
                f"WUMPUS_TUI_EXPLAINER must be one of {', '.join(get_args(Backend))}, "
                f"got {explainer!r}"
            )
        raw_timeout = _text(environ, "WUMPUS_TUI_LLM_TIMEOUT", None)
        try:
            timeout = DEFAULT_TIMEOUT_SECONDS if raw_timeout is None else float(raw_timeout)
        except ValueError:
            raise ValueError(
                f"WUMPUS_TUI_LLM_TIMEOUT must be a number of seconds, got {raw_timeout!r}"
            ) from None
        if not timeout > 0:
            raise ValueError(f"WUMPUS_TUI_LLM_TIMEOUT must be positive, got {raw_timeout!r}")
        return cls(
            explainer=explainer,  # type: ignore[arg-type]
            gemini_api_key=_key(environ, "GEMINI_API_KEY", "GOOGLE_API_KEY"),
            gemini_model=_text(environ, "WUMPUS_TUI_GEMINI_MODEL", DEFAULT_GEMINI_MODEL)
            or DEFAULT_GEMINI_MODEL,
            gemini_base_url=_text(environ, "WUMPUS_TUI_GEMINI_BASE_URL", None),
            openai_base_url=_text(environ, "WUMPUS_TUI_OPENAI_BASE_URL", DEFAULT_OPENAI_BASE_URL)
            or DEFAULT_OPENAI_BASE_URL,
            openai_model=_text(environ, "WUMPUS_TUI_OPENAI_MODEL", DEFAULT_OPENAI_MODEL)
            or DEFAULT_OPENAI_MODEL,
            openai_api_key=_key(environ, "OPENAI_API_KEY"),
            timeout=timeout,
            temperature=_number(environ, "WUMPUS_TUI_LLM_TEMPERATURE", float),
            seed=_number(environ, "WUMPUS_TUI_LLM_SEED", int),
        )


def resolve_explainer_settings(
    choice: str | None = None,
    environ: Mapping[str, str] | None = None,
    *,
    base: ExplainerSettings | None = None,
) -> ExplainerSettings:
    """The explainer settings to use: the backend `choice` on top of `base`, or of the
    settings read from `environ` (None: this process's environment).

    The one place that decides the explainer: the app (a session's backend), the CLI (its
    `--explainer`) and the experiment all call it. `choice` None keeps the backend of `base`
    or of WUMPUS_TUI_EXPLAINER; a choice wins over WUMPUS_TUI_EXPLAINER, even a malformed
    one. Raises ValueError naming the problem: a choice that is no backend, or a bad
    variable (WUMPUS_TUI_LLM_TIMEOUT=soon). Never checks keys (see `missing_key`).
    """
    backends = get_args(Backend)
    if choice is not None and choice not in backends:
        raise ValueError(f"the explainer must be one of {', '.join(backends)}, got {choice!r}")
    if base is None:
        environ = os.environ if environ is None else environ
        if choice is not None:
            environ = {**environ, "WUMPUS_TUI_EXPLAINER": choice}
        base = ExplainerSettings.from_env(environ)
    if choice is None or base.explainer == choice:
        return base
    return replace(base, explainer=choice)  # type: ignore[arg-type]


def _number(environ: Mapping[str, str], name: str, kind: type) -> Any:
    """A numeric variable (`kind` float or int), None when unset; ValueError naming it."""
    raw = _text(environ, name, None)
    if raw is None:
        return None
    try:
        return kind(raw)
    except ValueError:
        what = "a number" if kind is float else "a whole number"
        raise ValueError(f"{name} must be {what}, got {raw!r}") from None
