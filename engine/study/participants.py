"""Participants (DESIGN §15): who they are, their condition, their code's hash, their consent.

`participants.json` holds one record per participant, written atomically under the study's
lock. This module is the file's model and the balanced assignment; `Study` does the locking.

Balanced blocks: the participants assigned by the study (`assigned: balanced`) fill blocks
of as many places as there are conditions, each block holding every condition once, in an
order drawn from the study's seed and the block's number. So among them the arms never
differ by more than one, at any moment, whatever the sizes of the adds. A participant put in
a condition by the researcher (`--condition`: `assigned: chosen`) takes no place in a block:
chosen participants are counted apart (the report names them), and they never shift the
balanced sequence.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from engine.demonstrations import now_iso
from engine.file_limits import read_limited
from engine.session.models import Condition
from engine.study.codes import CodeKey
from engine.study.errors import StudyError

PARTICIPANTS_SCHEMA_VERSION = 1
"""The version of `participants.json` this code writes and reads."""

MAX_PARTICIPANTS_FILE_BYTES = 16 * 1024 * 1024
"""Largest `participants.json` read (a participant is ~300 bytes)."""

PARTICIPANT_ID_PATTERN = r"^P[0-9]{3,6}$"
"""'P001', 'P002', ... ('P1000' after 'P999')."""

Assigned = Literal["balanced", "chosen"]
"""How a participant got their condition: the study's balanced blocks, or the researcher."""

Consent = Literal["pending", "agreed", "declined"]
"""Where the participant's consent stands."""


class Participant(BaseModel):
    """One participant of a study, as stored in `participants.json`."""

    model_config = ConfigDict(frozen=True, extra="forbid", use_attribute_docstrings=True)

    id: str = Field(pattern=PARTICIPANT_ID_PATTERN)
    """'P001', ...: also the id (and file name) of the participant's session."""
    condition: Condition
    """The condition the participant teaches under."""
    assigned: Assigned
    """'balanced' (the study's blocks) or 'chosen' (the researcher's `--condition`)."""
    salt: str = Field(pattern=r"^[0-9a-f]{16,128}$")
    """The salt of the code's hash, hex."""
    code_hash: str = Field(pattern=r"^[0-9a-f]{32,128}$")
    """HMAC-SHA256 (keyed by the code stretched with `hashlib.scrypt`, `ParticipantsFile.
    code_key`) of `salt`, hex (`engine.study.codes`); the code itself is not kept."""
    created: str
    """ISO 8601 time the participant was added."""
    consent: Consent = "pending"
    """'pending' until the participant answers the consent screen."""
    consent_at: str | None = None
    """ISO 8601 time of the consent answer, once given."""

    @property
    def number(self) -> int:
        """The participant's number (P007 → 7)."""
        return int(self.id[1:])


@dataclass(frozen=True)
class NewParticipant:
    """A participant just added, with the code in clear: shown once, never stored."""

    participant: Participant
    code: str


def participant_id(number: int) -> str:
    """'P001' for 1, ..., 'P999', 'P1000'."""
    return f"P{number:03d}"


class ParticipantsFile(BaseModel):
    """The content of `participants.json`."""

    model_config = ConfigDict(frozen=True, extra="forbid", use_attribute_docstrings=True)

    schema_version: Literal[1] = PARTICIPANTS_SCHEMA_VERSION
    """Version of the participants file format."""
    code_key: CodeKey
    """How the study stretches its codes before each participant's salted hash."""
    participants: tuple[Participant, ...] = ()
    """Every participant, in the order added."""

    @field_validator("participants")
    @classmethod
    def _unique_ids(cls, value: tuple[Participant, ...]) -> tuple[Participant, ...]:
        ids = [p.id for p in value]
        repeated = sorted({i for i in ids if ids.count(i) > 1})
        if repeated:
            raise ValueError(f"participant ids are repeated: {', '.join(repeated)}")
        return value

    def with_participants(self, participants: tuple[Participant, ...]) -> ParticipantsFile:
        """The same file with these participants (validated: ids stay unique)."""
        return ParticipantsFile(code_key=self.code_key, participants=participants)

    def to_bytes(self) -> bytes:
        """The file's bytes (UTF-8 JSON, one participant per line block)."""
        return (json.dumps(self.model_dump(mode="json"), indent=1) + "\n").encode("utf-8")


def read_participants(path: Path) -> ParticipantsFile:
    """The validated participants in `path`; `StudyError` naming the file and the problem."""
    from engine.study.settings import validation_problem

    try:
        raw = read_limited(path, MAX_PARTICIPANTS_FILE_BYTES)
    except FileNotFoundError as error:
        raise StudyError("is missing (the study has no participants file)", path=path) from error
    except OSError as error:
        raise StudyError(f"cannot be read ({error.strerror or error})", path=path) from error
    try:
        data = json.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as error:
        raise StudyError("is not UTF-8 text", path=path) from error
    except json.JSONDecodeError as error:
        raise StudyError(f"is not valid JSON ({error})", path=path) from error
    try:
        return ParticipantsFile.model_validate(data)
    except ValidationError as error:
        raise StudyError(validation_problem(error), path=path) from error


def block_order(conditions: tuple[str, ...], seed: int, block: int) -> tuple[str, ...]:
    """The conditions in block `block`'s order: a permutation drawn from (seed, block)."""
    rng = np.random.default_rng([seed, block])
    return tuple(conditions[i] for i in rng.permutation(len(conditions)))


def balanced_conditions(
    conditions: tuple[str, ...], seed: int, already: int, count: int
) -> list[str]:
    """The conditions of the next `count` balanced participants after `already` of them."""
    size = len(conditions)
    out = []
    for position in range(already, already + count):
        out.append(block_order(conditions, seed, position // size)[position % size])
    return out


def new_participant(
    number: int, condition: str, assigned: Assigned, key: CodeKey
) -> NewParticipant:
    """A participant numbered `number` with a fresh code; only the code's hash is kept."""
    from engine.study.codes import new_code, new_salt, participant_hash

    code = new_code()
    salt = new_salt()
    participant = Participant(
        id=participant_id(number),
        condition=condition,  # type: ignore[arg-type]
        assigned=assigned,
        salt=salt,
        code_hash=participant_hash(key.stretch(code), salt),
        created=now_iso(),
    )
    return NewParticipant(participant, code)
