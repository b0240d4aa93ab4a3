"""`StudySettings` (DESIGN §15): what a study is, stored as `study.toml` in its folder.

Typed and validated like a session file: the title, the conditions compared, the world, the
loop and the explainer every participant's session is made with, the study's rounds, and the
seed of its balanced assignment. The file has its own schema version. It is read with
`tomllib` and written by the small writer below (the values are a handful of scalars in two
tables; no dependency is needed for that).
"""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from engine.explanation.types import Backend
from engine.file_limits import read_limited
from engine.safe_field import SafeText
from engine.session.models import Condition, LoopSettings, WorldSettings
from engine.study.errors import StudyError

STUDY_SCHEMA_VERSION = 1
"""The version of `study.toml` this code writes and reads."""

MAX_STUDY_FILE_BYTES = 256 * 1024
"""Largest `study.toml` read (it holds a few dozen short lines)."""

MAX_ROUNDS_LIMIT = 50
"""Most corrective rounds a study may ask of a participant."""


class StudySettings(BaseModel):
    """A study's settings: what every participant's session is made with, and how they are
    assigned to conditions."""

    model_config = ConfigDict(frozen=True, extra="forbid", use_attribute_docstrings=True)

    schema_version: Literal[1] = STUDY_SCHEMA_VERSION
    """Version of the study file format."""
    title: SafeText = Field(default="Wumpus TUI study", min_length=1, max_length=200)
    """The study's title, shown to participants and in the report (outside text: made safe)."""
    conditions: tuple[Condition, ...] = ("explained", "shap-only", "none")
    """The conditions compared, at least one, none repeated; the order of the arms in reports."""
    world: WorldSettings = Field(default_factory=WorldSettings)
    """The world every participant plays in."""
    loop: LoopSettings = Field(default_factory=LoopSettings)
    """The corrective loop every participant's session runs."""
    explainer: Backend = "offline"
    """The explainer backend of the `explained` condition: 'offline', 'gemini' or 'openai'."""
    max_rounds: int = Field(default=2, ge=0, le=MAX_ROUNDS_LIMIT)
    """Corrective rounds after round 0 a participant gives at most (round 0 always runs)."""
    seed: int = Field(default=0, ge=0)
    """Seed of the balanced assignment's block orders."""

    @field_validator("conditions")
    @classmethod
    def _distinct_conditions(cls, value: tuple[str, ...]) -> tuple[str, ...]:
        if not value:
            raise ValueError("give at least one condition")
        repeated = sorted({c for c in value if value.count(c) > 1})
        if repeated:
            raise ValueError(f"conditions are repeated: {', '.join(repeated)}")
        return value

    @field_validator("title")
    @classmethod
    def _title_has_words(cls, value: str) -> str:
        if not value.strip():
            raise ValueError("the title is empty")
        return value


def validation_problem(error: ValidationError) -> str:
    """The first problem pydantic found, as 'field: message' (dotted field path)."""
    first = error.errors()[0]
    where = ".".join(str(part) for part in first.get("loc", ()))
    message = str(first.get("msg", "is not valid")).removeprefix("Value error, ")
    return f"{where}: {message}" if where else message


def read_settings(path: Path) -> StudySettings:
    """The validated settings in `path`; `StudyError` naming the file and the problem."""
    try:
        raw = read_limited(path, MAX_STUDY_FILE_BYTES)
    except FileNotFoundError as error:
        raise StudyError("there is no study here (no study.toml)", path=path) from error
    except OSError as error:
        raise StudyError(f"cannot be read ({error.strerror or error})", path=path) from error
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as error:
        raise StudyError("is not UTF-8 text", path=path) from error
    except tomllib.TOMLDecodeError as error:
        raise StudyError(f"is not valid TOML ({error})", path=path) from error
    version = data.get("schema_version")
    if version != STUDY_SCHEMA_VERSION:
        raise StudyError(
            f"schema_version is {version!r}; this program reads version {STUDY_SCHEMA_VERSION}",
            path=path,
        )
    try:
        return StudySettings.model_validate(data)
    except ValidationError as error:
        raise StudyError(validation_problem(error), path=path) from error


HEADER = (
    "# Wumpus TUI study settings (DESIGN §15), written by `wumpus-tui study new`.\n"
    "# Every participant's session is made with the [world] and [loop] below; change them\n"
    "# before the first participant joins, never during the study.\n"
)


def settings_toml(settings: StudySettings) -> str:
    """The text of `study.toml` for `settings` (read back by `read_settings` to the same)."""
    data = settings.model_dump(mode="json")
    lines = [HEADER]
    tables = {key: value for key, value in data.items() if isinstance(value, dict)}
    for key, value in data.items():
        if key not in tables:
            lines.append(f"{key} = {_toml_value(value)}\n")
    for name, table in tables.items():
        lines.append(f"\n[{name}]\n")
        lines.extend(f"{key} = {_toml_value(value)}\n" for key, value in table.items())
    return "".join(lines)


def _toml_value(value: Any) -> str:
    """One TOML value: a string, whole number, float, boolean or array of those."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"cannot store {value!r} in study.toml")
        return repr(value)
    if isinstance(value, str):
        return _toml_string(value)
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_toml_value(item) for item in value) + "]"
    raise TypeError(f"no TOML form for {type(value).__name__}")


def _toml_string(text: str) -> str:
    """A TOML basic string: JSON's escapes are TOML's, and every control is escaped."""
    body = json.dumps(text, ensure_ascii=False)[1:-1]
    return '"' + "".join(f"\\u{ord(ch):04x}" if ord(ch) == 0x7F else ch for ch in body) + '"'
