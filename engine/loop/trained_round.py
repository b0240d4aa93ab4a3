"""What a trained round keeps, read back: its IRL settings and its reward network.

A round resumed after training (the app quit between stages) must explain the network it
saved, not one retrained with whatever the defaults are now.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from engine.session.models import RoundRecord

if TYPE_CHECKING:
    from engine.irl import IRLSettings
    from engine.irl.network import RewardNetwork


def stored_irl_settings(record: RoundRecord) -> IRLSettings | None:
    """The `IRLSettings` a round was trained with (None before it was trained).

    What older files lacked was filled in as their version ran when they were migrated
    (`engine.session.migration`), so this is exactly what trained the saved network.
    """
    if record.hyperparameters is None:
        return None
    return record.hyperparameters.to_irl_settings()


def learner_settings(learner: str) -> IRLSettings:
    """The default `IRLSettings` of a session's learner ('people' or 'paper', DESIGN §5)."""
    from engine.irl import IRLSettings

    if learner == "paper":
        return IRLSettings.paper()
    if learner == "people":
        return IRLSettings()
    raise ValueError(f"learner must be 'people' or 'paper', got {learner!r}")


def stored_reward_function(record: RoundRecord) -> RewardNetwork | None:
    """The saved network of a trained round (a numpy reward function), if it was saved."""
    if not record.reward_network:
        return None
    from engine.irl.network import RewardNetwork

    settings = stored_irl_settings(record)
    if settings is None:
        return None
    return RewardNetwork.from_state_dict(record.reward_network, settings.shape)
