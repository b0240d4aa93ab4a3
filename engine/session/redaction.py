"""Keep API keys out of session files, whatever text (an error message, a reply) carries them.

Explainers never put a key in an `Explanation` (`engine.explanation.llm` redacts every reply
as it arrives), but an SDK error message can echo one; the store passes every file's bytes
through `redact_secrets` before writing, as a last guard. What a secret is, and the plain-text
form, is `engine.redaction`'s one rule.
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping

from engine.redaction import MIN_SECRET_LENGTH as MIN_SECRET_LENGTH
from engine.redaction import REDACTED, redact_text, secret_values
from engine.redaction import SECRET_SUFFIXES as SECRET_SUFFIXES
from engine.redaction import secret_forms as secret_forms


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
    return redact_text(text, environ=environ)
