"""Bring session files of older schema versions up to `SCHEMA_VERSION`, one step at a time.

Session files outlive releases (long studies, archived data), so a renamed key must never make
an old file unreadable: each version bump adds one function here that rewrites the raw JSON
of version n into version n + 1, and loading runs them in order.

Version 0 (the prototype's files) differs from version 1 in that it has no `schema_version`
key, calls the slip probability `world.slip_probability`, has no `loop` or `explainer` keys
(the defaults applied), and stores a round's choice as "continue" / "stop".
Version 2 added the learner of DESIGN §5: `loop.learner`, `failure_weight`, `recency_weight`,
`rounds[].training_weights` and `demonstrations[].excluded`.
Version 3 split a round's free-form `hyperparameters` into two typed parts: the learner's
settings stay under `hyperparameters` (null until trained), the pipeline's notes move to
`rounds[].pipeline`, whose `stage_seconds` are keyed by the stage names of `stages_done`.
Version 4 added `loop.confirm_endings` (a move that would end the game asks first); the
games of an older file were played without that question, so it migrates as false.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from pathlib import Path
from typing import Any

from engine.session.errors import SessionError
from engine.session.models import SCHEMA_VERSION

Migration = Callable[[dict[str, Any]], dict[str, Any]]


def _v0_to_v1(data: dict[str, Any]) -> dict[str, Any]:
    """Version 0 → 1: `slip_probability` → `slip`; "continue"/"stop" → "correct"/"finish"."""
    world = data.get("world")
    if isinstance(world, dict) and "slip_probability" in world and "slip" not in world:
        world["slip"] = world.pop("slip_probability")
    data.setdefault("explainer", "offline")
    rounds = data.get("rounds")
    if isinstance(rounds, list):
        renamed = {"continue": "correct", "stop": "finish"}
        for record in rounds:
            if isinstance(record, dict) and record.get("choice") in renamed:
                record["choice"] = renamed[record["choice"]]
    data["schema_version"] = 1
    return data


def _v1_to_v2(data: dict[str, Any]) -> dict[str, Any]:
    """Version 1 → 2 (learning from people, DESIGN §5): a version-1 file was trained by the
    paper's learner with equal weights and nothing excluded, so it says exactly that."""
    loop = data.get("loop")
    if isinstance(loop, dict):
        loop.setdefault("learner", "paper")
    elif loop is None:
        data["loop"] = {"learner": "paper"}
    rounds = data.get("rounds")
    if isinstance(rounds, list):
        for record in rounds:
            if isinstance(record, dict) and isinstance(record.get("training_set"), list):
                record.setdefault(
                    "training_weights",
                    {i: 1.0 for i in record["training_set"] if isinstance(i, str)},
                )
    data["schema_version"] = 2
    return data


_STAGE_NAMES = {
    "sample": "sampled",
    "train": "trained",
    "evaluate": "evaluated",
    "attribute": "attributed",
    "explain": "explained",
}
"""Version 2's keys of `stage_seconds` → the stage names of `stages_done` (one vocabulary)."""

_AS_IT_RAN = {"reward_spread": 0.0, "time_never_pays": False}
"""Learner settings a version-2 file may lack, as the version that wrote it trained: a round
stored without `reward_spread` had no smoothness prior, one without `time_never_pays` the
paper's free-sign reward."""


def _v2_to_v3(data: dict[str, Any]) -> dict[str, Any]:
    """Version 2 → 3: `hyperparameters["pipeline"]` → `pipeline`; an empty dict → null."""
    rounds = data.get("rounds")
    for record in rounds if isinstance(rounds, list) else ():
        if not isinstance(record, dict) or not isinstance(record.get("hyperparameters"), dict):
            continue
        settings = dict(record["hyperparameters"])
        pipeline = settings.pop("pipeline", None)
        if isinstance(pipeline, dict):
            times = pipeline.get("stage_seconds")
            if isinstance(times, dict):
                renamed = {_STAGE_NAMES.get(key, key): value for key, value in times.items()}
                pipeline = {**pipeline, "stage_seconds": renamed}
            record["pipeline"] = pipeline
        elif pipeline is not None:
            record["pipeline"] = pipeline  # not a dict: refused, named, when the file loads
        record["hyperparameters"] = {**_AS_IT_RAN, **settings} if settings else None
    data["schema_version"] = 3
    return data


def _v3_to_v4(data: dict[str, Any]) -> dict[str, Any]:
    """Version 3 → 4: `loop.confirm_endings` is false, as those games were played."""
    loop = data.get("loop")
    if isinstance(loop, dict):
        loop.setdefault("confirm_endings", False)
    elif loop is None:
        data["loop"] = {"confirm_endings": False}
    data["schema_version"] = 4
    return data


MIGRATIONS: dict[int, Migration] = {0: _v0_to_v1, 1: _v1_to_v2, 2: _v2_to_v3, 3: _v3_to_v4}
"""MIGRATIONS[n] rewrites a version-n file into version n + 1."""


def schema_version_of(data: dict[str, Any], path: Path | str | None = None) -> int:
    """The file's schema version (0 when the key is absent); SessionError if it is not a number."""
    version = data.get("schema_version", 0)
    if isinstance(version, bool) or not isinstance(version, int) or version < 0:
        raise SessionError(
            f"schema_version must be a whole number, found {version!r}",
            path=path,
            field="schema_version",
        )
    return version


def migrate(data: dict[str, Any], path: Path | str | None = None) -> dict[str, Any]:
    """Return `data` rewritten to the current schema (a copy when anything changed).

    Raises `SessionError` for a file written by a newer Wumpus TUI, whose format this version
    cannot know; such a file is left alone.
    """
    version = schema_version_of(data, path)
    if version > SCHEMA_VERSION:
        raise SessionError(
            f"it was made by a newer Wumpus TUI (schema version {version}; this version reads "
            f"up to {SCHEMA_VERSION}). Update Wumpus TUI to open it; the file was not changed.",
            path=path,
            field="schema_version",
        )
    if version == SCHEMA_VERSION:
        return data
    data = copy.deepcopy(data)
    while version < SCHEMA_VERSION:
        data = MIGRATIONS[version](data)
        version += 1
    return data
