"""Keep API keys out of session files, whatever text (an error message, a reply) carries them.

Explainers must never put a key in an `Explanation`, but an SDK error message can echo one;
the store passes every file's bytes through `redact_secrets` before writing, as a last guard.
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Mapping

SECRET_SUFFIXES = ("API_KEY", "_KEY", "_TOKEN", "_SECRET", "_PASSWORD")
"""Environment variables whose names end so are treated as secrets."""

MIN_SECRET_LENGTH = 8
"""Shorter values (e.g. 'true', '1') are too likely to occur by chance to be replaced."""

REDACTED = "[redacted]"


def secret_forms(value: str) -> set[str]:
    """Every form in which a secret `value` may be echoed: as set, trimmed (what the settings
    and the SDKs send, issue 12: `GEMINI_API_KEY=' sk-...'`), and URL-quoted."""
    from urllib.parse import quote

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


def redact_secrets(data: bytes, environ: Mapping[str, str] | None = None) -> bytes:
    """`data` (JSON text) with every occurrence of a secret value replaced by '[redacted]'.

    The value is matched as it appears inside a JSON string (escaped), so the result stays
    valid JSON whenever the secret only ever occurs inside strings.
    """
    for value in secret_values(environ):
        encoded = json.dumps(value, ensure_ascii=False)[1:-1].encode("utf-8")
        # Any letter case: a service may echo a key lower-cased in its error message.
        data = re.sub(re.escape(encoded), REDACTED.encode(), data, flags=re.IGNORECASE)
    return data


def redact_plain(text: str, environ: Mapping[str, str] | None = None) -> str:
    """Plain `text` (a log line, a traceback) with every secret value, in any case, replaced."""
    for value in secret_values(environ):
        text = re.sub(re.escape(value), REDACTED, text, flags=re.IGNORECASE)
    return text
