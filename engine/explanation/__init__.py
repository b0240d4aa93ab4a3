"""Explanations of a round (DESIGN §8): prompts, explainers (offline, gemini, openai), checks.

Light to import: the LLM SDKs are imported only inside the requests that use them.
"""

from __future__ import annotations

from engine.explanation.base import Explainer
from engine.explanation.checks import advises_failure, check_explanation, importance_agreement
from engine.explanation.consistency import (
    ChangeAgreement,
    ConsistencyResult,
    consistency_of,
    measure_consistency,
)
from engine.explanation.context import ExplanationContext, build_manual, build_prompt
from engine.explanation.factory import make_explainer
from engine.explanation.offline import OFFLINE_MODEL, OfflineExplainer, offline_explanation
from engine.explanation.prompts import load_template, read_prompt
from engine.explanation.settings import ApiKey, ExplainerSettings, resolve_explainer_settings
from engine.explanation.types import Check, Explanation, Recommendation

__all__ = [
    "OFFLINE_MODEL",
    "ApiKey",
    "ChangeAgreement",
    "Check",
    "ConsistencyResult",
    "Explainer",
    "ExplainerSettings",
    "Explanation",
    "ExplanationContext",
    "OfflineExplainer",
    "Recommendation",
    "advises_failure",
    "build_manual",
    "build_prompt",
    "check_explanation",
    "consistency_of",
    "importance_agreement",
    "load_template",
    "make_explainer",
    "measure_consistency",
    "offline_explanation",
    "read_prompt",
    "resolve_explainer_settings",
]
