"""A study's sessions folder as three flat tables a researcher loads in one line.

`rounds` has one row per session and round (settings, condition, learner, outcome rates,
mean return, the Shapley summary per feature, rating, fallbacks, explainer and model);
`demonstrations` one row per game (its number as the person saw it, outcome, length, round,
excluded, source); `interview` one
row per session and answered question. Every column has one fixed type, the same for every
study (`export_columns`); CSV is always written (stdlib `csv`, with `schema.json` giving the
types); Parquet needs pyarrow (`pip install 'wumpus-tui[parquet]'`) and is written with the
Arrow schema. A file that cannot be read, or holds a value its column cannot (a seed of
2**90 in an int64 column), is listed in `StudyTables.skipped` and left out: one bad file never
stops a study's export. Writing is `export_write`'s: atomic, no link followed, 0600.

Fields added by later schema versions (`excluded`, `learner`, the training weights) are read
with defaults, so files from before and after them export alike; `confirm_endings` says
whether a move that would end a game asked first (false for files from before the question).
"""

from __future__ import annotations

import contextlib
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from engine.features import FEATURE_NAMES
from engine.session.errors import SessionError
from engine.session.export_columns import (
    SCHEMA_FILE,
    TABLES,
    check_row_types,
    column_names,
    schema_document,
    table_file,
)
from engine.session.export_write import ExportError, csv_writer, parquet_writer, write_files
from engine.session.models import INTERVIEW_QUESTIONS, RoundRecord, Session
from engine.session.store import SessionStore

ExportFormat = Literal["csv", "parquet"]
__all__ = ["TABLES", "ExportError", "StudyTables", "study_tables", "write_tables"]

ROUND_COLUMNS: tuple[str, ...] = column_names("rounds")
"""Columns of the rounds table, in order; a value not reached yet (e.g. no rating) is empty."""

DEMONSTRATION_COLUMNS: tuple[str, ...] = column_names("demonstrations")
"""Columns of the demonstrations table; `game` is the number the person saw ("game 9": the
session's ninth, left-out games counted); `trained_in_rounds` lists rounds as "0;1"."""

INTERVIEW_COLUMNS: tuple[str, ...] = column_names("interview")
"""Columns of the interview table (long format: one row per answered question)."""

COLUMNS = {"rounds": ROUND_COLUMNS, "demonstrations": DEMONSTRATION_COLUMNS}
COLUMNS["interview"] = INTERVIEW_COLUMNS
_SETTINGS_COUNT = ROUND_COLUMNS.index("round")
"""The settings columns come first: every round row starts with its session's settings."""
_SHAP_STATS = ("mean", "std", "mean_abs", "direction", "effect")


@dataclass(frozen=True)
class StudyTables:
    """The three tables of a study, and the files that could not be read (path, reason)."""

    rounds: list[dict[str, Any]] = field(default_factory=list)
    demonstrations: list[dict[str, Any]] = field(default_factory=list)
    interview: list[dict[str, Any]] = field(default_factory=list)
    sessions: int = 0
    skipped: list[tuple[Path, str]] = field(default_factory=list)

    def table(self, name: str) -> list[dict[str, Any]]:
        """One table's rows by name ("rounds", "demonstrations" or "interview")."""
        if name not in TABLES:
            raise ValueError(f"unknown table {name!r}; the tables are {', '.join(TABLES)}")
        return getattr(self, name)


def session_files(folder: Path) -> list[Path]:
    """The session files of a folder: `*.json`, not hidden (temporary files), by name."""
    return sorted(
        path for path in folder.glob("*.json") if not path.name.startswith(".") and path.is_file()
    )


def study_tables(folder: Path | str) -> StudyTables:
    """Read every session file of `folder` into the three tables.

    Raises `SessionError` only when the folder itself is missing or is not a folder.
    """
    folder = Path(folder).expanduser()
    if not folder.is_dir():
        raise SessionError(f"the sessions folder {folder} does not exist or is not a folder")
    store = SessionStore(folder)
    tables = StudyTables()
    sessions = 0
    for path in session_files(folder):
        try:
            session = store.load(path)
        except SessionError as error:
            reason = f"{error.field}: {error.problem}" if error.field else error.problem
            tables.skipped.append((path, reason))
            continue
        except (OSError, ValueError) as error:
            tables.skipped.append((path, str(error) or type(error).__name__))
            continue
        rows = {
            "rounds": round_rows(session),
            "demonstrations": demonstration_rows(session),
            "interview": interview_rows(session),
        }
        misfit = _misfit(rows)
        if misfit is not None:
            tables.skipped.append((path, misfit))
            continue
        sessions += 1
        for name in TABLES:
            tables.table(name).extend(rows[name])
    return StudyTables(
        tables.rounds, tables.demonstrations, tables.interview, sessions, tables.skipped
    )


def _settings(session: Session) -> dict[str, Any]:
    loop, world = session.loop, session.world
    return {
        "session_id": session.id,
        "session_name": session.name,
        "condition": session.condition,
        "learner": getattr(loop, "learner", "paper"),
        "explainer": session.explainer,
        "sampling": loop.sampling,
        "failure_weight": getattr(loop, "failure_weight", None),
        "recency_weight": getattr(loop, "recency_weight", None),
        "confirm_endings": loop.confirm_endings,
        "map_name": world.map_name,
        "slip": world.slip,
        "monster_start": str(world.monster_start),
        "max_steps": world.max_steps,
        "map_seed": world.map_seed,
    }


def round_rows(session: Session) -> list[dict[str, Any]]:
    """One row per round of `session` (`ROUND_COLUMNS`)."""
    settings = _settings(session)
    return [{**settings, **_round_columns(record)} for record in session.rounds]


def _round_columns(record: RoundRecord) -> dict[str, Any]:
    row: dict[str, Any] = dict.fromkeys(ROUND_COLUMNS[_SETTINGS_COUNT:])
    weights = getattr(record, "training_weights", None) or None
    row.update(
        round=record.index,
        seed=record.seed,
        sample_seed=record.sample_seed,
        training_games=len(record.training_set),
        sampled_games=len(record.sampled_ids),
        training_weight_total=float(sum(weights.values())) if weights else None,
        training_seconds=record.training_seconds,
        rating=record.rating,
        choice=record.choice,
        stages_done=";".join(record.stages_done),
    )
    if record.evaluation is not None:
        row.update(record.evaluation.model_dump())
    for summary in record.shap or ():
        if summary.name in FEATURE_NAMES:
            for stat in _SHAP_STATS:
                row[f"shap_{summary.name}_{stat}"] = getattr(summary, stat)
    explanation = record.explanation
    if explanation is not None:
        kinds = [check.kind for check in explanation.checks]
        row.update(
            explanation_backend=explanation.backend,
            explanation_model=explanation.model,
            explanation_answered_model=getattr(explanation, "answered_model", None),
            explanation_temperature=getattr(explanation, "temperature", None),
            explanation_seed=getattr(explanation, "sampling_seed", None),
            fallbacks=int(explanation.fallback_from is not None),
            fallback_from=explanation.fallback_from,
            contradictions=kinds.count("contradiction"),
            checks=len(kinds),
        )
    return row


def demonstration_rows(session: Session) -> list[dict[str, Any]]:
    """One row per game of `session` (`DEMONSTRATION_COLUMNS`)."""
    trained: dict[str, list[str]] = {}
    for record in session.rounds:
        for demo_id in record.training_set:
            trained.setdefault(demo_id, []).append(str(record.index))
    return [
        {
            "session_id": session.id,
            "condition": session.condition,
            "learner": getattr(session.loop, "learner", "paper"),
            "slip": session.world.slip,
            "demonstration_id": demo.id,
            "game": number,
            "round": demo.round,
            "source": demo.source,
            "outcome": demo.outcome,
            "length": demo.length,
            "return": demo.return_,
            "excluded": bool(getattr(demo, "excluded", False)),
            "trained_in_rounds": ";".join(trained.get(demo.id, [])),
            "created_at": demo.created_at,
        }
        for number, demo in enumerate(session.demonstrations, start=1)
    ]


def interview_rows(session: Session) -> list[dict[str, Any]]:
    """One row per answered closing question (`INTERVIEW_COLUMNS`), in the questions' order."""
    if session.interview is None:
        return []
    answers = session.interview.answers
    return [
        {
            "session_id": session.id,
            "condition": session.condition,
            "question": key,
            "wording": wording,
            "answer": answers[key],
            "completed_at": session.interview.completed_at,
        }
        for key, wording in INTERVIEW_QUESTIONS
        if key in answers
    ]


def _misfit(rows: dict[str, list[dict[str, Any]]]) -> str | None:
    """The first value of a session's rows that its column's type cannot hold, or None."""
    for name, table_rows in rows.items():
        for row in table_rows:
            problem = check_row_types(name, row)
            if problem is not None:
                return f"{name} table, {problem}"
    return None


def export_files(export_format: ExportFormat) -> list[str]:
    """The files an export of `export_format` writes, relative to its folder."""
    return [SCHEMA_FILE, *(table_file(name, export_format) for name in TABLES)]


def write_tables(
    tables: StudyTables,
    out: Path | str,
    export_format: ExportFormat = "csv",
    *,
    force: bool = False,
) -> list[Path]:
    """Write `schema.json` and each table (`<table>/<table>.<format>`) into the folder `out`
    (made if need be); return the files written.

    Refuses (`ExportError`, nothing written) to replace an existing export unless `force`,
    and always when files were found but none could be read: a folder of unreadable files
    never overwrites a good export with empty tables. Parquet raises `RuntimeError` when
    pyarrow is not installed.
    """
    if export_format not in ("csv", "parquet"):
        raise ValueError(f"format must be 'csv' or 'parquet', got {export_format!r}")
    if tables.sessions == 0 and tables.skipped:
        raise ExportError(
            f"none of the {len(tables.skipped)} session files could be read, so nothing was "
            f"written (what {out} holds was left as it is)"
        )
    make = csv_writer if export_format == "csv" else parquet_writer
    schema = (json.dumps(schema_document(export_format), indent=2) + "\n").encode("utf-8")
    files = {SCHEMA_FILE: lambda stream: stream.write(schema)}
    for name in TABLES:
        files[table_file(name, export_format)] = make(name, tables.table(name))
    written = write_files(out, files, force=force)
    other = "parquet" if export_format == "csv" else "csv"
    for name in TABLES:  # a table's folder holds one format, or a folder read breaks
        with contextlib.suppress(FileNotFoundError):
            os.unlink(Path(out).expanduser() / table_file(name, other))
    return written
