"""What a trained round keeps, read back: its IRL settings and its reward network.

A round resumed after training (the app quit between stages) must explain the network it
saved, not one retrained with whatever the defaults are now.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from engine.session.models import RoundRecord

if TYPE_CHECKING:
    from engine.irl import IRLSettings


def stored_irl_settings(hyperparameters: dict[str, Any]) -> IRLSettings:
    """The `IRLSettings` a round was trained with, from its stored hyperparameters.

    Keys a newer version added are filled as the version that wrote the file ran: a round
    stored without `reward_spread` was trained without that prior, and one stored without
    `time_never_pays` by the paper's free-sign reward.
    """
    import dataclasses

    from engine.irl import IRLSettings

    known = {f.name for f in dataclasses.fields(IRLSettings)}
    values = {k: v for k, v in hyperparameters.items() if k in known}
    values.setdefault("reward_spread", 0.0)
    values.setdefault("time_never_pays", False)
    return IRLSettings(**values)


def learner_settings(learner: str) -> IRLSettings:
    """The default `IRLSettings` of a session's learner ('people' or 'paper', DESIGN §5)."""
    from engine.irl import IRLSettings

    if learner == "paper":
        return IRLSettings.paper()
    if learner == "people":
        return IRLSettings()
    raise ValueError(f"learner must be 'people' or 'paper', got {learner!r}")


def stored_reward_function(record: RoundRecord) -> Callable[[Any], Any] | None:
    """The saved network of a trained round as a numpy reward function, if it was saved."""
    if not record.reward_network:
        return None
    from engine.irl.network import RewardNetwork

    shape = stored_irl_settings(record.hyperparameters).shape
    return RewardNetwork.from_state_dict(record.reward_network, shape)
