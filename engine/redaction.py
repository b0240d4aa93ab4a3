"""API keys taken out of text: the one rule of what a secret is and how it is replaced.

A service may echo the key it was sent (an error body quoting the `Authorization` header, a
proxy that reflects the request into the reply), and such text is shown, logged, saved and
exported. The explainer redacts every reply with this module before anything else sees it
(`engine.explanation.llm`); the session writer and the error log use it as a last guard.
No pydantic, no SDK: a leaf every layer may use.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable, Mapping
from urllib.parse import quote

SECRET_SUFFIXES = ("API_KEY", "_KEY", "_TOKEN", "_SECRET", "_PASSWORD")
"""Environment variables whose names end so are treated as secrets."""

MIN_SECRET_LENGTH = 8
"""Shorter values (e.g. 'true', '1') are too likely to occur by chance to be replaced."""

REDACTED = "[redacted]"


def secret_forms(value: str) -> set[str]:
    """Every form in which a secret `value` may be echoed: as set, trimmed (what the settings
    and the SDKs send: `GEMINI_API_KEY=' sk-...'`), and URL-quoted."""
    forms = {value, value.strip()}
    forms |= {quote(form, safe="") for form in list(forms)}
    return {form for form in forms if len(form) >= MIN_SECRET_LENGTH}


def secret_values(environ: Mapping[str, str] | None = None) -> list[str]:
    """Every form (`secret_forms`) of the secret-looking environment variables, longest first."""
    env = os.environ if environ is None else environ
    values: set[str] = set()
    for name, value in env.items():
        if name.upper().endswith(SECRET_SUFFIXES):
            values |= secret_forms(value)
    return sorted(values, key=len, reverse=True)


def redact_text(
    text: str, secrets: Iterable[str] = (), environ: Mapping[str, str] | None = None
) -> str:
    """`text` with every form of `secrets` and of the environment's secrets, in any letter
    case (a service may echo a key lower-cased), replaced by '[redacted]'."""
    values = set(secret_values(environ))
    for secret in secrets:
        values |= secret_forms(secret)
    for value in sorted(values, key=len, reverse=True):
        if value.lower() in text.lower():
            text = re.sub(re.escape(value), REDACTED, text, flags=re.IGNORECASE)
    return text
