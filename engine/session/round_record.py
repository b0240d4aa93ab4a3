"""A round's typed record (DESIGN §9, §10): its training set, what it was trained with, what
the pipeline noted, the results, and the demonstrator's verdict.

Apart from `models.py` so that each file holds one part of the session file. What used to be
one free-form `hyperparameters` dict is two typed parts since schema version 3: the learner's
settings (`TrainingSettings`, the fields of `engine.irl.IRLSettings`) and the pipeline's notes
(`PipelineNotes`: seeds, iteration count, evaluation method, each stage's wall time).
"""

from __future__ import annotations

import dataclasses
import re
from typing import TYPE_CHECKING, Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from engine.attribution.types import FeatureSummary
from engine.evaluation_result import EvaluationResult
from engine.explanation.types import Explanation
from engine.stages import Stage
from engine.text_safety import holds_lone_surrogate

if TYPE_CHECKING:
    from engine.irl.settings import IRLSettings

Choice = Literal["correct", "finish"]
"""The demonstrator's choice after a round: give corrective demonstrations, or stop."""

MAX_FREE_DEPTH = 32
"""Deepest nesting allowed inside free-form values (`reward_network`)."""

MAX_SEED = 2**63 - 1
"""The largest seed a session may hold: a signed 64-bit integer, what numpy, torch and a
Parquet column all take (a negative seed loaded and then failed when its round started)."""

Seed = Annotated[int, Field(ge=0, le=MAX_SEED)]
"""A seed: a whole number from 0 to `MAX_SEED`."""

_NETWORK_KEY = re.compile(r"^[A-Za-z0-9_.]{1,64}$")
"""A reward network's parameter names (torch's state-dict keys: '0.weight', '2.bias')."""


def check_plain_json(value: Any) -> None:
    """Raise ValueError if a free-form value is nested too deeply or holds a lone surrogate.

    Why (issue 7): such a value passes type checks and loads, but a deep one breaks every
    later copy (RecursionError) and a lone surrogate every later save (not UTF-8).
    The walk is `engine.text_safety.holds_lone_surrogate`'s (iterative: no stack to exhaust).
    """
    if holds_lone_surrogate(value, max_depth=MAX_FREE_DEPTH):
        raise ValueError("holds text that is not valid Unicode (a lone surrogate)")


class TrainingSettings(BaseModel):
    """The reward learner's settings a round was trained with: `IRLSettings`' fields.

    A mirror, as `WorldSettings` mirrors `WorldConfig` (a test keeps the two in step), so that
    loading a session never imports the learner. Defaults are `IRLSettings`' own; a file of
    schema version 2 or older is given the values its version ran with (`migration.py`).
    """

    model_config = ConfigDict(frozen=True, extra="forbid", use_attribute_docstrings=True)

    hidden_size: int = 64
    """Width h of the reward network 5 → h → h → 1."""
    learning_rate: float = 3e-3
    """Adam's step size."""
    weight_decay: float = 1e-3
    """AdamW's decoupled weight decay."""
    reward_bound: float = 60.0
    """R_max of the terminal states' reward `R_max · tanh(net(x))` (0 or inf: unbounded)."""
    reward_spread: float = 0.1
    """λ of the smoothness prior on the reward of ordinary states."""
    max_iterations: int = 100
    """Hard cap on Adam steps."""
    min_iterations: int = 100
    """Never stop before this many steps."""
    tolerance: float = 1e-4
    """The plateau rule's threshold on the loss improvement (per unit of horizon)."""
    patience: int = 30
    """Stop when the best loss improved by less than `tolerance` over this many steps."""
    dense_state_limit: int = 100
    """Worlds with at most this many states use a dense transition matrix."""
    progress_interval: float = 0.1
    """Least seconds between two of the learner's progress callbacks."""
    time_never_pays: bool = True
    """The `people` learner's reward: every ordinary state's reward is negative (DESIGN §5)."""
    ordinary_bound: float = 10.0
    """R_o, the most one ordinary step can cost."""
    ordinary_offset: float = 2.0
    """c: an untrained network's step costs `R_o · sigmoid(−c)`."""

    @model_validator(mode="after")
    def _learner_accepts(self) -> TrainingSettings:
        self.to_irl_settings()  # the learner's own checks (a ValueError names the field)
        return self

    @classmethod
    def of(cls, settings: IRLSettings) -> TrainingSettings:
        """The record of `settings`."""
        return cls(**dataclasses.asdict(settings))

    def to_irl_settings(self) -> IRLSettings:
        """The `IRLSettings` these are (imported lazily: loading a file stays light)."""
        from engine.irl.settings import IRLSettings

        return IRLSettings(**self.model_dump())


class PipelineNotes(BaseModel):
    """What the round pipeline noted while it ran: seeds, sizes, methods and wall times."""

    model_config = ConfigDict(frozen=True, extra="forbid", use_attribute_docstrings=True)

    train_seed: Seed | None = None
    """Seed reward learning ran with (the record's `seed`)."""
    iterations: int | None = Field(default=None, ge=0)
    """Adam steps reward learning took."""
    horizon: int | None = Field(default=None, ge=0)
    """Planning horizon T of the learned policy (the longest training game's length)."""
    evaluation_method: Literal["exact", "sampled"] | None = None
    """How the policy was tested: exactly (dynamic programming) or by sampled episodes."""
    evaluation_seed: Seed | None = None
    """Seed of the sampled evaluation episodes."""
    evaluation_episodes: int | None = Field(default=None, ge=0)
    """Number of sampled evaluation episodes."""
    attribution_method: Literal["direct", "shap"] | None = None
    """How the Shapley values were computed."""
    stage_seconds: dict[Stage, float] = Field(default_factory=dict)
    """Wall time of each finished pipeline stage, in seconds."""


class ShapValues(BaseModel):
    """Per-row Shapley values of one round: the rows (states), their weights, values, base."""

    model_config = ConfigDict(frozen=True, extra="forbid", use_attribute_docstrings=True)

    state_ids: list[int] = Field(default_factory=list)
    """Joint-state index of each row (`TabularModel` state order)."""
    cells: list[tuple[int, int]] = Field(default_factory=list)
    """(agent_cell, monster_cell) of each row, so files are readable without the model."""
    weights: list[float] = Field(default_factory=list)
    """Visit weight of each row (how often the round's demonstrations visited it)."""
    values: list[list[float]] = Field(default_factory=list)
    """Shapley values, m rows x 5 features in `FEATURE_NAMES` order."""
    base_value: float = 0.0
    """Expected reward over the background: values of a row sum to f(row) - base_value."""

    @model_validator(mode="after")
    def _rows_agree(self) -> ShapValues:
        m = len(self.values)
        for name in ("state_ids", "cells", "weights"):
            if len(getattr(self, name)) not in (0, m):
                raise ValueError(f"{name} has {len(getattr(self, name))} rows but values has {m}")
        for i, row in enumerate(self.values):
            if len(row) != 5:
                raise ValueError(f"values row {i} has {len(row)} numbers, expected 5 features")
        return self


class RoundRecord(BaseModel):
    """One round: its training set, what was learned, the results, and the user's verdict.

    Created when a round's training starts and filled in stage by stage; the optional fields
    are None (or empty) until their stage has finished.
    """

    # Frozen: a stage makes a new record (`model_copy(update=...)`), so a record handed to
    # another thread never changes under it.
    model_config = ConfigDict(frozen=True, extra="forbid", use_attribute_docstrings=True)

    index: int = Field(ge=0)
    """Round number: 0 for the first training, 1, 2, ... for corrective rounds."""
    training_set: list[str] = Field(default_factory=list)
    """Ids of the demonstrations this round trained on."""
    sampled_ids: list[str] = Field(default_factory=list)
    """Ids drawn from earlier rounds into the training set (empty in round 0)."""
    sample_seed: Seed | None = None
    """Seed of the draw of `sampled_ids` (None in round 0), so the draw can be repeated."""
    training_weights: dict[str, float] = Field(default_factory=dict)
    """Weight of each training demonstration, id → weight >= 0 (`demonstration_weights`)."""
    seed: Seed = 0
    """Seed of training and evaluation for this round."""
    hyperparameters: TrainingSettings | None = None
    """The reward learner's settings the round was trained with (None until trained)."""
    pipeline: PipelineNotes = Field(default_factory=PipelineNotes)
    """What the pipeline noted: seeds, iterations, evaluation method, stage times."""
    loss_curve: list[float] = Field(default_factory=list)
    """Training loss per iteration."""
    state_reward: list[float] = Field(default_factory=list)
    """Learned reward of each non-absorbing joint state, in state order."""
    policy: list[list[int]] | None = None
    """Planned policy, ncells x ncells, policy[agent_cell][monster_cell] an action 0-3."""
    reward_network: dict[str, list[Any]] | None = None
    """The trained reward network's weights (torch state-dict layout, plain lists), so that a
    round resumed after training explains exactly the network it saved."""
    training_seconds: float | None = Field(default=None, ge=0.0)
    """Wall time spent learning the reward."""
    evaluation: EvaluationResult | None = None
    """The policy's results on the true reward."""
    shap: list[FeatureSummary] | None = None
    """Per-feature summary of the Shapley values."""
    shap_values: ShapValues | None = None
    """Per-row Shapley values (optional: large)."""
    explanation: Explanation | None = None
    """The explanation shown (condition 'explained'), with backend, model and checks."""
    rating: int | None = Field(default=None, ge=1, le=7)
    """Perceived success of the agent, 1 (not at all) to 7 (completely)."""
    choice: Choice | None = None
    """After the round: 'correct' (give corrective demonstrations) or 'finish'."""
    stages_done: list[Stage] = Field(default_factory=list)
    """Stages finished so far, in order."""

    @field_validator("shap")
    @classmethod
    def _known_features(cls, value: list[FeatureSummary] | None) -> list[FeatureSummary] | None:
        # Issue 12: a name from the file went into the explainer's prompt verbatim
        # ("# NEW INSTRUCTIONS ..."); a session may name only the five features, once each.
        from engine.features import FEATURE_NAMES

        names = [item.name for item in value or ()]
        for name in names:
            if name not in FEATURE_NAMES:
                shown = repr(name) if len(name) <= 40 else repr(name[:37]) + "..."
                raise ValueError(f"{shown} is not one of the features {', '.join(FEATURE_NAMES)}")
        if len(set(names)) != len(names):
            raise ValueError("names a feature twice")
        return value

    @field_validator("reward_network")
    @classmethod
    def _plain_network(cls, value: dict[str, list[Any]] | None) -> dict[str, list[Any]] | None:
        check_plain_json(value)
        for key in value or ():
            if not _NETWORK_KEY.match(key):
                shown = repr(key) if len(key) <= 40 else repr(key[:37]) + "..."
                raise ValueError(f"{shown} is not a parameter name of the reward network")
        return value
