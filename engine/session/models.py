"""The session file's typed models (DESIGN §10, §14): settings, demonstrations, rounds, interview.

A session is the whole record of one demonstrator's work; it is saved after every step and
analysed by researchers, so every field is typed, documented, and checked on load.
Cross-field rules (unique ids, cells inside the map, policy shape) live in `validation.py`.
"""

from __future__ import annotations

import json
import unicodedata
from typing import TYPE_CHECKING, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from engine.demonstrations import Demonstration, IsoTime, now_iso
from engine.explanation.types import Backend
from engine.safe_field import SafeText
from engine.session.ids import SESSION_ID_PATTERN, SESSION_NAME_CHARS
from engine.session.replaced import replaced
from engine.session.round_record import MAX_FREE_DEPTH as MAX_FREE_DEPTH
from engine.session.round_record import MAX_SEED as MAX_SEED
from engine.session.round_record import Choice as Choice
from engine.session.round_record import PipelineNotes as PipelineNotes
from engine.session.round_record import RoundRecord, Seed
from engine.session.round_record import ShapValues as ShapValues
from engine.session.round_record import TrainingSettings as TrainingSettings
from engine.session.round_record import check_plain_json as check_plain_json
from engine.text_safety import safe_text

if TYPE_CHECKING:
    from engine.world import WorldConfig

SCHEMA_VERSION = 4
"""The schema version this code writes; older files are migrated on load (`migration.py`)."""

Condition = Literal["explained", "shap-only", "none"]
"""Study condition: explanation shown, SHAP numbers and chart only, or metrics only (§9)."""

Sampling = Literal["uniform", "recency"]
"""How the earlier demonstrations of a corrective round's training set are drawn (§9)."""

Learner = Literal["people", "paper"]
"""Which reward learner a session trains with (DESIGN §5): `people` (time never pays,
weighted games; the default) or `paper` (equal weights, reward free in sign)."""


MAX_STEPS_LIMIT = 10_000
"""Longest episode limit a session may ask for (issue 12: the schema took any number, and a
file asking for 10**9 steps hung every evaluation of it)."""

MAX_EPISODES = 1_000_000
"""Most evaluation episodes a session may ask for (10**12 ran out of memory)."""

INTERVIEW_QUESTIONS: tuple[tuple[str, str], ...] = (
    ("understood", "Did you understand what the agent had learned from your demonstrations?"),
    ("helpful", "Did the explanations help you decide how to change your demonstrations?"),
    ("trust", "Did you trust what the explanations said about the agent?"),
    ("effort", "How much effort did the corrective demonstrations take?"),
    ("success", "How successful do you think the agent became in the end?"),
    ("improve", "What would have made teaching the agent easier?"),
)
"""The six closing questions, as (key, wording); `Interview.answers` is keyed by these keys."""


def map_cell_count(map_name: str) -> int:
    """Number of cells of the map `map_name` ("4x4" → 16, "8x8" → 64, "16x16" → 256).

    The world's own rule (`engine.world.map_names.parse_map_name`), so a name loads exactly
    when the world can build it; sessions check cells against the map without building it.
    Raises ValueError naming the accepted names.
    """
    from engine.world.map_names import parse_map_name

    nrow, ncol = parse_map_name(map_name)
    return nrow * ncol


class WorldSettings(BaseModel):
    """The world of a session; the same fields as `engine.world.WorldConfig`."""

    model_config = ConfigDict(frozen=True, extra="forbid", use_attribute_docstrings=True)

    map_name: str = "4x4"
    """Which map: '4x4' (default), '8x8', or a generated 'NxN'."""
    slip: float = Field(default=0.0, ge=0.0, le=1.0)
    """Probability that the executed action is drawn uniformly from all four actions."""
    monster_start: Literal["random"] | int = "random"
    """'random' (uniform over the track) or the monster's start cell."""
    max_steps: int = Field(default=100, ge=1, le=MAX_STEPS_LIMIT)
    """Episodes are truncated after this many steps (outcome 'timeout')."""
    map_seed: Seed = 0
    """Seed of a generated map (ignored for 4x4 and 8x8)."""

    @field_validator("map_name")
    @classmethod
    def _known_map_shape(cls, value: str) -> str:
        map_cell_count(value)
        return value

    @model_validator(mode="after")
    def _monster_start_on_map(self) -> WorldSettings:
        start = self.monster_start
        if isinstance(start, int) and not 0 <= start < self.ncells:
            raise ValueError(
                f"monster_start {start} is outside the {self.map_name} map "
                f"(cells 0 to {self.ncells - 1})"
            )
        # Issue 12: one validation. What the world itself refuses ('4x5', '65x65', a monster
        # start off the track) is refused here too, so a file never loads and then crashes.
        try:
            self.to_config()
        except ValueError as error:
            raise ValueError(str(error)) from None
        return self

    @property
    def ncells(self) -> int:
        """Number of cells of the map."""
        return map_cell_count(self.map_name)

    def to_config(self) -> WorldConfig:
        """The `engine.world.WorldConfig` of these settings (imported lazily: layers)."""
        from engine.world import WorldConfig

        return WorldConfig(
            map_name=self.map_name,
            slip=self.slip,
            monster_start=self.monster_start,
            max_steps=self.max_steps,
            map_seed=self.map_seed,
        )


class LoopSettings(BaseModel):
    """How the corrective loop runs (§9): counts per round, sampling, evaluation, seed."""

    model_config = ConfigDict(frozen=True, extra="forbid", use_attribute_docstrings=True)

    initial_demonstrations: int = Field(default=15, ge=1)
    """Demonstrations given before round 0 is trained."""
    corrective_demonstrations: int = Field(default=5, ge=1)
    """New (corrective) demonstrations given for each later round."""
    sampled_demonstrations: int = Field(default=10, ge=0)
    """Earlier demonstrations drawn (without replacement) into each later training set."""
    sampling: Sampling = "uniform"
    """How the earlier demonstrations are drawn: 'uniform' or recency-weighted."""
    episodes: int = Field(default=1000, ge=1, le=MAX_EPISODES)
    """Episodes sampled to evaluate each round's policy on the true reward."""
    seed: Seed = 0
    """Base seed of the session; each round's seeds derive from it and are stored."""
    learner: Learner = "people"
    """The reward learner: 'people' (time never pays, weighted games) or 'paper' (§5)."""
    failure_weight: float = Field(default=0.3, ge=0.0, le=1000.0, allow_inf_nan=False)
    """Weight of a game that did not reach the goal (eaten, hole, timeout), learner 'people'."""
    recency_weight: float = Field(default=3.0, ge=0.0, le=1000.0, allow_inf_nan=False)
    """Weight multiplier of a corrective round's own new games, learner 'people'."""
    confirm_endings: bool = True
    """A person's move that would certainly end the game (into a hole, or onto the
    monster's cell) asks first, and the same key again makes it (DESIGN §12): one wrong key
    should not cost a game. The question is never a step of the demonstration, and the
    world's slips still apply to the move once made. A researcher may switch it off (a
    study's `loop` settings, or this field); files from before it were played without."""


class Interview(BaseModel):
    """The demonstrator's answers to the closing questions (`INTERVIEW_QUESTIONS`)."""

    model_config = ConfigDict(frozen=True, extra="forbid", use_attribute_docstrings=True)

    answers: dict[str, SafeText] = Field(default_factory=dict)
    """Answer per question key; unanswered questions are absent."""
    completed_at: IsoTime | None = None
    """ISO 8601 time the interview was finished."""

    @field_validator("answers")
    @classmethod
    def _known_questions(cls, value: dict[str, str]) -> dict[str, str]:
        known = {key for key, _ in INTERVIEW_QUESTIONS}
        unknown = sorted(set(value) - known)
        if unknown:
            raise ValueError(f"unknown interview questions {unknown}; known: {sorted(known)}")
        return value


class Session(BaseModel):
    """One demonstrator's session: settings, every demonstration, every round, the interview."""

    # Frozen: every change makes a new session (`changed` and the `with_*` methods below,
    # validated; or `model_copy(update=...)`, not), so one is handed between threads and
    # kept as a snapshot without a deep copy, and only its writer (the App, the CLI's loop)
    # decides what is saved. The store checks the whole session again on every save, so a
    # session that would not load is never written.
    model_config = ConfigDict(frozen=True, extra="forbid", use_attribute_docstrings=True)

    schema_version: int = SCHEMA_VERSION
    """Version of the file format; files of older versions are migrated on load."""
    id: str = Field(pattern=SESSION_ID_PATTERN.pattern)
    """File-name-safe id, e.g. 'alice-3f9a1c'; the file is '<id>.json'."""
    name: str = Field(min_length=1, max_length=SESSION_NAME_CHARS)
    """Name the user gave the session."""
    created_at: IsoTime = Field(default_factory=now_iso)
    """ISO 8601 time the session was created."""
    condition: Condition = "explained"
    """Study condition: 'explained', 'shap-only' or 'none'."""
    explainer: Backend = "offline"
    """Explainer backend chosen: 'offline', 'gemini' or 'openai'."""
    world: WorldSettings = Field(default_factory=WorldSettings)
    """The world the demonstrations are given in."""
    loop: LoopSettings = Field(default_factory=LoopSettings)
    """Corrective-loop settings."""
    demonstrations: list[Demonstration] = Field(default_factory=list)
    """Every finished demonstration, in the order given."""
    rounds: list[RoundRecord] = Field(default_factory=list)
    """Every round, rounds[i].index == i."""
    interview: Interview | None = None
    """Closing interview answers, once given."""

    @field_validator("name")
    @classmethod
    def _printable_name(cls, value: str) -> str:
        # C1 controls too (issue 7): U+009B is a terminal's CSI, and listings print names.
        if any(unicodedata.category(ch) == "Cc" for ch in value):
            raise ValueError("the name contains control characters")
        return safe_text(value)  # issue 12: bidi overrides (U+202E) are dropped too

    @model_validator(mode="after")
    def _consistent(self) -> Session:
        from engine.session.validation import check_session

        check_session(self)
        return self

    def demonstration(self, demonstration_id: str) -> Demonstration:
        """The demonstration with this id (KeyError if there is none)."""
        for demo in self.demonstrations:
            if demo.id == demonstration_id:
                return demo
        raise KeyError(demonstration_id)

    def demonstrations_of_round(self, index: int) -> list[Demonstration]:
        """The demonstrations given for round `index`, in order."""
        return [d for d in self.demonstrations if d.round == index]

    def game_label(self, demonstration_id: str) -> str:
        """How people call a game: 'game 7' is the session's seventh (KeyError if none)."""
        for i, demo in enumerate(self.demonstrations):
            if demo.id == demonstration_id:
                return f"game {i + 1}"
        raise KeyError(demonstration_id)

    def next_demonstration_id(self) -> str:
        """A fresh id in the simulators' style ('d000', 'd001', ...)."""
        taken = {d.id for d in self.demonstrations}
        n = len(self.demonstrations)
        while f"d{n:03d}" in taken:
            n += 1
        return f"d{n:03d}"

    def changed(self, **fields: Any) -> Session:
        """A new session with `fields` replaced, validated as a loaded one is.

        Cheap: the parts not replaced are already-validated models and are not checked
        again; the replaced fields and the cross-field rules (`check_session`) are. Unlike a
        bare `model_copy(update=...)`, a change that would make the file unloadable raises
        here (pydantic's `ValidationError`, a `ValueError`), where it was made.
        """
        return replaced(self, **fields)

    def with_demonstration(self, demonstration: Demonstration) -> Session:
        """This session with one more finished demonstration."""
        return self.changed(demonstrations=[*self.demonstrations, demonstration])

    def with_round(self, record: RoundRecord) -> Session:
        """This session with `record` as `rounds[record.index]` (replaced, or appended next)."""
        rounds = list(self.rounds)
        if record.index < len(rounds):
            rounds[record.index] = record
        else:
            rounds.append(record)  # a gap is refused by the cross-field rules
        return self.changed(rounds=rounds)

    def with_round_changes(self, index: int, **fields: Any) -> Session:
        """This session with fields of round `index` changed (rating, choice, stages_done)."""
        return self.with_round(replaced(self.rounds[index], **fields))

    def with_excluded(self, demonstration_id: str, excluded: bool) -> Session:
        """This session with one game left out of learning (or taken back); KeyError if none."""
        self.demonstration(demonstration_id)
        demonstrations = [
            replaced(d, excluded=excluded) if d.id == demonstration_id else d
            for d in self.demonstrations
        ]
        return self.changed(demonstrations=demonstrations)

    def to_json_bytes(self) -> bytes:
        """The file's bytes: UTF-8 JSON with the documented keys (aliases such as `return`)."""
        # json.dumps, not model_dump_json: pydantic writes NaN as null, which would not load
        # back into a float field (a diverged loss curve must not make a file unreadable).
        data = self.model_dump(mode="python", by_alias=True)
        return (json.dumps(data, indent=1, ensure_ascii=False) + "\n").encode("utf-8")
