"""The export's columns: one fixed type and one note per column, the same for every study.

A type that followed the content broke every study comparison: a column empty in one study
(`rating`, `explanation_temperature`, `explanation_seed`) came back as `null` from Parquet
and as text from polars' CSV reader, and two studies' tables no longer combined. Here each
column has its type once; Parquet is written with the Arrow schema built from it, and the
CSVs carry `schema.json` beside them with the same types for every reader (Arrow, polars,
pandas, DuckDB), so `concat` of any two exports works, empty columns included.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

from engine.features import FEATURE_NAMES

ColumnType = Literal["string", "int64", "float64", "bool"]
"""The four column types; every integer is a signed 64-bit integer, every number a double."""

INT64_MIN, INT64_MAX = -(2**63), 2**63 - 1

TABLES = ("rounds", "demonstrations", "interview")

SCHEMA_FILE = "schema.json"
"""The column types and notes, written at the top of every export (CSV and Parquet)."""

EXPORT_FORMAT_VERSION = 2
"""Version of the export's layout: 2 puts each table in its own folder (`rounds/rounds.csv`)
and writes `schema.json`; version 1 (flat `rounds.csv`, types read from the content) is gone."""

FORMULA_PREFIXES = ("=", "+", "-", "@", "\t", "\r")
"""A CSV text cell starting with one of these is a live formula in a spreadsheet (OWASP)."""

CSV_NOTE = (
    "CSV only: a text cell that began with = + - @, a tab or a carriage return is written with "
    "a ' before it, so a spreadsheet shows it as text instead of running it as a formula "
    "(OWASP's advice on CSV injection). Parquet holds every value exactly. Empty cells are null."
)


_CSV_TEXT = "; in CSV a leading ' is added before = + - @, a tab or a carriage return (OWASP)"


@dataclass(frozen=True)
class Column:
    """One column of an export table: its name, its one type, and what it holds."""

    name: str
    type: ColumnType
    note: str


_S, _I, _F, _B = "string", "int64", "float64", "bool"


def _settings() -> tuple[Column, ...]:
    return (
        Column("session_id", _S, "the session's id (its file is <id>.json)"),
        Column("session_name", _S, "the name the session was given"),
        Column("condition", _S, "study condition: explained, shap-only or none"),
        Column("learner", _S, "reward learner: people or paper"),
        Column("explainer", _S, "explainer chosen for the session: offline, gemini or openai"),
        Column("sampling", _S, "how earlier games are drawn: uniform or recency"),
        Column("failure_weight", _F, "weight of a game that did not reach the goal"),
        Column("recency_weight", _F, "weight multiplier of a round's own new games"),
        Column(
            "confirm_endings",
            _B,
            "a move that would end the game in a hole or on the monster asked first "
            "(false for sessions from before the question)",
        ),
        Column("map_name", _S, "the map: 4x4, 8x8 or NxN"),
        Column("slip", _F, "probability that the ice slips"),
        Column("monster_start", _S, "'random' or the monster's start cell, as text"),
        Column("max_steps", _I, "episode limit (outcome timeout)"),
        Column("map_seed", _I, "seed of a generated map"),
    )


def _rounds() -> tuple[Column, ...]:
    shap = []
    for name in FEATURE_NAMES:
        shap += [
            Column(f"shap_{name}_mean", _F, f"visit-weighted mean Shapley value of {name}"),
            Column(f"shap_{name}_std", _F, f"visit-weighted standard deviation for {name}"),
            Column(f"shap_{name}_mean_abs", _F, f"visit-weighted mean |Shapley value| of {name}"),
            Column(f"shap_{name}_direction", _F, f"rank correlation of {name} with its values"),
            Column(f"shap_{name}_effect", _S, f"the effect named for {name}"),
        ]
    return (
        *_settings(),
        Column("round", _I, "round number: 0, then 1, 2, ... for corrective rounds"),
        Column("seed", _I, "seed of the round's training and evaluation"),
        Column("sample_seed", _I, "seed of the draw of earlier games (empty in round 0)"),
        Column("training_games", _I, "games in the training set"),
        Column("sampled_games", _I, "earlier games drawn into the training set"),
        Column("training_weight_total", _F, "sum of the training games' weights"),
        Column("training_seconds", _F, "wall time of reward learning"),
        Column("episodes", _I, "evaluation episodes; 0 means the rates are exact"),
        Column("mean_return", _F, "mean return of the learned policy on the true reward"),
        Column("win_rate", _F, "share of episodes reaching the goal"),
        Column("eaten_rate", _F, "share of episodes eaten by the monster"),
        Column("hole_rate", _F, "share of episodes in a hole"),
        Column("timeout_rate", _F, "share of episodes that ran out of steps"),
        *shap,
        Column("rating", _I, "perceived success, 1 to 7 (empty until rated)"),
        Column("choice", _S, "after the round: correct or finish"),
        Column("explanation_backend", _S, "explainer that wrote the explanation"),
        Column("explanation_model", _S, "model asked"),
        Column("explanation_answered_model", _S, "model the service said answered"),
        Column("explanation_temperature", _F, "sampling temperature sent (empty: default)"),
        Column("explanation_seed", _I, "sampling seed sent (empty: none)"),
        Column("fallbacks", _I, "1 if the explanation fell back to the offline text"),
        Column("fallback_from", _S, "the backend that failed, when it fell back"),
        Column("contradictions", _I, "checks that found a contradiction"),
        Column("checks", _I, "checks attached to the explanation"),
        Column("stages_done", _S, "finished stages, ';'-separated"),
    )


def _demonstrations() -> tuple[Column, ...]:
    return (
        Column("session_id", _S, "the session's id"),
        Column("condition", _S, "study condition"),
        Column("learner", _S, "reward learner"),
        Column("slip", _F, "probability that the ice slips"),
        Column("demonstration_id", _S, "the game's id in its session"),
        Column("game", _I, "the game's number as the person saw it (left-out games counted)"),
        Column("round", _I, "the round the game was given for"),
        Column("source", _S, "human, naive, optimal or corrective"),
        Column("outcome", _S, "goal, hole, eaten or timeout"),
        Column("length", _I, "steps"),
        Column("return", _F, "sum of the steps' rewards"),
        Column("excluded", _B, "left out of learning by the demonstrator"),
        Column("trained_in_rounds", _S, "rounds that trained on the game, e.g. '0;1'"),
        Column("created_at", _S, "ISO 8601 time the game finished"),
    )


def _interview() -> tuple[Column, ...]:
    return (
        Column("session_id", _S, "the session's id"),
        Column("condition", _S, "study condition"),
        Column("question", _S, "the question's key"),
        Column("wording", _S, "the question as asked"),
        Column("answer", _S, "the answer as typed"),
        Column("completed_at", _S, "ISO 8601 time the interview was finished"),
    )


TABLE_COLUMNS: dict[str, tuple[Column, ...]] = {
    "rounds": _rounds(),
    "demonstrations": _demonstrations(),
    "interview": _interview(),
}
"""Each table's columns, in order."""


def column_names(table: str) -> tuple[str, ...]:
    """The column names of `table`, in order."""
    return tuple(column.name for column in TABLE_COLUMNS[table])


def table_file(table: str, export_format: str) -> str:
    """Where a table lives inside an export: `<table>/<table>.<format>`.

    One folder per table, so a folder read (`pq.read_table("out/rounds")`,
    `pl.read_parquet("out/rounds")`) reads one table; and `schema.json` at the top makes a
    read of the whole export fail loudly instead of merging the three tables into one.
    """
    return f"{table}/{table}.{export_format}"


_ARROW = {"string": "string", "int64": "int64", "float64": "double", "bool": "bool"}
_POLARS = {"string": "String", "int64": "Int64", "float64": "Float64", "bool": "Boolean"}
_PANDAS = {"string": "string", "int64": "Int64", "float64": "Float64", "bool": "boolean"}
_DUCKDB = {"string": "VARCHAR", "int64": "BIGINT", "float64": "DOUBLE", "bool": "BOOLEAN"}


def arrow_schema(table: str) -> Any:
    """The pyarrow schema of `table` (pyarrow imported here: it is an optional extra)."""
    import pyarrow as pa

    types = {
        "string": pa.string(),
        "int64": pa.int64(),
        "float64": pa.float64(),
        "bool": pa.bool_(),
    }
    return pa.schema(
        [
            pa.field(column.name, types[column.type], nullable=True, metadata={"note": column.note})
            for column in TABLE_COLUMNS[table]
        ],
        metadata={"table": table, "export_format_version": str(EXPORT_FORMAT_VERSION)},
    )


def schema_document(export_format: str) -> dict[str, Any]:
    """The content of `schema.json`: per table its file and, per column, the type and note.

    The same for every study (it depends only on the format), so it can be diffed, and it
    names the type in each reader's words (`arrow`, `polars`, `pandas`, `duckdb`).
    """
    return {
        "export_format_version": EXPORT_FORMAT_VERSION,
        "format": export_format,
        "note": (
            "One table per folder; read a table's folder or file, never the whole export. "
            "Every column has one type whatever the study holds; empty cells are null. "
            + (CSV_NOTE if export_format == "csv" else "Parquet holds every value exactly.")
        ),
        "tables": {
            table: {
                "file": table_file(table, export_format),
                "columns": [
                    {
                        "name": column.name,
                        "type": column.type,
                        "arrow": _ARROW[column.type],
                        "polars": _POLARS[column.type],
                        "pandas": _PANDAS[column.type],
                        "duckdb": _DUCKDB[column.type],
                        "note": column.note
                        + (_CSV_TEXT if export_format == "csv" and column.type == "string" else ""),
                    }
                    for column in TABLE_COLUMNS[table]
                ],
            }
            for table in TABLES
        },
    }


def check_row_types(table: str, row: dict[str, Any]) -> str | None:
    """What in `row` does not fit its column's type (e.g. an integer past 64 bits), or None.

    Checked per session before anything is written, so one file holding a seed of 2**90 is
    skipped and named instead of aborting the Parquet writer half-way through a table.
    """
    for column in TABLE_COLUMNS[table]:
        value = row.get(column.name)
        if value is None:
            continue
        if column.type == "int64":
            if isinstance(value, bool) or not isinstance(value, int):
                return f"{column.name}: {value!r} is not a whole number"
            if not INT64_MIN <= value <= INT64_MAX:
                return f"{column.name}: {_short(value)} does not fit a 64-bit integer column"
        elif column.type == "float64":
            if isinstance(value, bool) or not isinstance(value, int | float):
                return f"{column.name}: {value!r} is not a number"
            try:
                float(value)
            except OverflowError:
                return f"{column.name}: {_short(value)} is too large for a number column"
        elif column.type == "bool" and not isinstance(value, bool):
            return f"{column.name}: {value!r} is not true/false"
        elif column.type == "string" and not isinstance(value, str):
            return f"{column.name}: {value!r} is not text"
    return None


def _short(value: int) -> str:
    """An integer for a message: itself when short, else 'a 28-digit number'."""
    text = str(value)
    return text if len(text) <= 24 else f"a {len(text.lstrip('-'))}-digit number"
