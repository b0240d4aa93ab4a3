"""`SafeText`: the pydantic string field for text that comes from outside (issue 12).

Every model field filled from a file or a service (explanation text, advice, check messages,
model names, interview answers) uses it, so text is made safe once, on the way in, whether
it comes from an LLM reply or from a session file being loaded.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import AfterValidator

from engine.text_safety import safe_text

SafeText = Annotated[str, AfterValidator(safe_text)]
"""A `str` without escape sequences, controls (but newline and tab) or bidi controls."""


def _feature_name(value: str) -> str:
    from engine.features import FEATURE_NAMES

    if value not in FEATURE_NAMES:
        shown = repr(value) if len(value) <= 40 else repr(value[:37]) + "..."
        raise ValueError(f"{shown} is not one of the features {', '.join(FEATURE_NAMES)}")
    return value


FeatureName = Annotated[str, AfterValidator(_feature_name)]
"""One of the five feature names, nothing else (issue 12: names from a file reach prompts,
reminders and check titles)."""
