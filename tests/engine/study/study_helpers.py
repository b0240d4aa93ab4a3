"""Helpers of the study tests: small study settings (few games, few evaluation episodes)."""

from __future__ import annotations

from engine.session import LoopSettings
from engine.study import StudySettings


def small_settings(**fields: object) -> StudySettings:
    """Study settings with a short loop (few games, few evaluation episodes)."""
    loop = LoopSettings(
        initial_demonstrations=4,
        corrective_demonstrations=2,
        sampled_demonstrations=2,
        episodes=50,
    )
    return StudySettings(**{"title": "Pilot", "loop": loop, "max_rounds": 1, **fields})
