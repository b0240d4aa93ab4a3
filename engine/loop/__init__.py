"""The corrective loop (DESIGN §9, §13): the round pipeline, training-set draws, the
corrective simulated demonstrator and the headless experiment.

Everything here is pure inputs → outputs (no globals), so the TUI can run a round in a thread
worker and the experiment can run sessions in parallel processes.
"""

from __future__ import annotations

from engine.loop.corrective import (
    CorrectiveDemonstrator,
    apply_recommendation,
    apply_recommendations,
    paper_rule_recommendations,
    recommendations_for,
)
from engine.loop.pipeline import (
    RoundCancelled,
    RoundOptions,
    explanation_context,
    pending_round_index,
    round_stages,
    run_round,
)
from engine.loop.sampling import TrainingDraw, derive_seed, draw_earlier, training_draw
from engine.stages import PIPELINE_STAGES, RoundProgress, Stage

__all__ = [
    "PIPELINE_STAGES",
    "CorrectiveDemonstrator",
    "RoundCancelled",
    "RoundOptions",
    "RoundProgress",
    "Stage",
    "TrainingDraw",
    "apply_recommendation",
    "apply_recommendations",
    "derive_seed",
    "draw_earlier",
    "explanation_context",
    "paper_rule_recommendations",
    "pending_round_index",
    "recommendations_for",
    "round_stages",
    "run_round",
    "training_draw",
]
