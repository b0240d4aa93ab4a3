"""The export's tables have one fixed type per column, the same for every study (issue 24):
two studies' tables combine in pyarrow, polars, pandas and DuckDB, from Parquet and from CSV
read with the published `schema.json`, even when one study leaves `rating`,
`explanation_temperature` and `explanation_seed` empty; and a directory read of the whole
export fails instead of merging the three tables into one."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from engine.session import SessionStore
from engine.session.export import study_tables, write_tables
from engine.session.export_columns import TABLE_COLUMNS, TABLES, arrow_schema, schema_document

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")
pacsv = pytest.importorskip("pyarrow.csv")
pl = pytest.importorskip("polars")

EXAMPLES = Path(__file__).resolve().parents[3] / "sessions"


def _study(folder: Path, *, filled: bool) -> Path:
    """The example sessions with every round's rating, temperature and seed emptied; with
    `filled`, one round of one session rated and its sampling settings set."""
    folder.mkdir()
    store = SessionStore(folder)
    for path in sorted(EXAMPLES.glob("*.json")):
        session = store.load(path)
        for record in session.rounds:
            changes: dict = {"rating": None}
            if record.explanation is not None:
                changes["explanation"] = record.explanation.model_copy(
                    update={"temperature": None, "sampling_seed": None}
                )
            session = session.with_round_changes(record.index, **changes)
        if filled and session.id == "example-two-rounds":
            explanation = session.rounds[0].explanation.model_copy(
                update={"temperature": 0.25, "sampling_seed": 7, "answered_model": "m-1"}
            )
            session = session.with_round_changes(0, rating=5, explanation=explanation)
        if not filled and session.id == "example-two-rounds":
            session = session.changed(name='=HYPERLINK("http://x/?"&A2)')
        store.save(session, path=folder / path.name)
    return folder


@pytest.fixture(scope="module")
def exports(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Study a (empty rating/temperature/seed) and study b (filled), each as CSV and Parquet."""
    root = tmp_path_factory.mktemp("exports")
    out = {}
    for name, filled in (("a", False), ("b", True)):
        tables = study_tables(_study(root / f"study-{name}", filled=filled))
        for export_format in ("csv", "parquet"):
            write_tables(tables, root / f"{name}-{export_format}", export_format)
            out[f"{name}-{export_format}"] = root / f"{name}-{export_format}"
    return out


def test_study_a_leaves_the_columns_empty_and_study_b_fills_them(exports) -> None:
    a = pq.read_table(exports["a-parquet"] / "rounds").to_pylist()
    b = pq.read_table(exports["b-parquet"] / "rounds").to_pylist()
    for column in ("rating", "explanation_temperature", "explanation_seed"):
        assert all(row[column] is None for row in a)
        assert any(row[column] is not None for row in b)


@pytest.mark.parametrize("table", TABLES)
def test_parquet_has_the_fixed_schema_and_concatenates(exports, table: str) -> None:
    a = pq.read_table(exports["a-parquet"] / table)
    b = pq.read_table(exports["b-parquet"] / table)
    expected = arrow_schema(table)
    assert a.schema.equals(expected) and b.schema.equals(expected)
    both = pa.concat_tables([b, a])
    assert both.num_rows == a.num_rows + b.num_rows
    joined = pl.concat(
        [
            pl.read_parquet(exports["b-parquet"] / table),
            pl.read_parquet(exports["a-parquet"] / table),
        ]
    )
    assert joined.height == both.num_rows


def _types(export: Path, table: str) -> list[dict]:
    return json.loads((export / "schema.json").read_text())["tables"][table]["columns"]


@pytest.mark.parametrize("table", TABLES)
def test_csv_read_with_the_published_types_concatenates(exports, table: str) -> None:
    columns = _types(exports["a-csv"], table)
    assert columns == _types(exports["b-csv"], table)  # the same for every study
    arrow_types = {c["name"]: pa.type_for_alias(c["arrow"]) for c in columns}
    read = [
        pacsv.read_csv(
            exports[f"{name}-csv"] / table / f"{table}.csv",
            convert_options=pacsv.ConvertOptions(column_types=arrow_types),
        )
        for name in ("a", "b")
    ]
    both = pa.concat_tables(read)
    assert [field.type for field in both.schema] == list(arrow_schema(table).types)

    polars_schema = {c["name"]: getattr(pl, c["polars"]) for c in columns}
    frames = [
        pl.read_csv(exports[f"{name}-csv"] / table / f"{table}.csv", schema=polars_schema)
        for name in ("a", "b")
    ]
    joined = pl.concat(frames)
    assert joined.height == both.num_rows
    assert dict(joined.schema) == {name: dtype() for name, dtype in polars_schema.items()}


def test_csv_and_parquet_hold_the_same_numbers(exports) -> None:
    columns = _types(exports["b-csv"], "rounds")
    arrow_types = {c["name"]: pa.type_for_alias(c["arrow"]) for c in columns}
    from_csv = pacsv.read_csv(
        exports["b-csv"] / "rounds" / "rounds.csv",
        convert_options=pacsv.ConvertOptions(column_types=arrow_types),
    ).to_pylist()
    from_parquet = pq.read_table(exports["b-parquet"] / "rounds").to_pylist()
    for csv_row, parquet_row in zip(from_csv, from_parquet, strict=True):
        for column in TABLE_COLUMNS["rounds"]:
            if column.type in ("int64", "float64", "bool"):
                assert csv_row[column.name] == parquet_row[column.name], column.name


def test_pandas_and_duckdb_read_with_the_published_types(exports) -> None:
    import pandas as pd

    duckdb = pytest.importorskip("duckdb")
    columns = _types(exports["a-csv"], "rounds")
    dtypes = {c["name"]: c["pandas"] for c in columns}
    frames = [
        pd.read_csv(exports[f"{n}-csv"] / "rounds" / "rounds.csv", dtype=dtypes) for n in "ab"
    ]
    both = pd.concat(frames)
    assert str(both["rating"].dtype) == "Int64" and both["rating"].notna().any()
    types = ", ".join(f"'{c['name']}': '{c['duckdb']}'" for c in columns)
    paths = [str(exports[f"{n}-csv"] / "rounds" / "rounds.csv") for n in "ab"]
    count = duckdb.sql(
        f"select count(rating) from read_csv({paths}, header=true, columns={{{types}}})"
    ).fetchall()[0][0]
    assert count == int(both["rating"].notna().sum())


def test_a_read_of_the_whole_export_fails_instead_of_merging(exports) -> None:
    with pytest.raises(pa.ArrowInvalid):
        pq.read_table(exports["a-parquet"])
    with pytest.raises(Exception, match=r"extension|schema|column"):
        pl.read_parquet(exports["a-parquet"])
    assert pq.read_table(exports["a-parquet"] / "rounds").num_rows > 0


def test_the_schema_document_is_the_same_for_every_study_and_names_the_csv_rule() -> None:
    document = schema_document("csv")
    assert set(document["tables"]) == set(TABLES)
    assert document["tables"]["rounds"]["file"] == "rounds/rounds.csv"
    assert "OWASP" in document["note"] and "Parquet holds every value exactly" in document["note"]
    kinds = {c["name"]: c["type"] for c in document["tables"]["rounds"]["columns"]}
    assert kinds["rating"] == "int64" and kinds["explanation_temperature"] == "float64"
    assert kinds["explanation_seed"] == "int64" and kinds["session_name"] == "string"


def test_the_csv_notes_of_text_columns_say_how_formulas_are_neutralised() -> None:
    def notes(export_format: str) -> dict[str, str]:
        columns = schema_document(export_format)["tables"]["interview"]["columns"]
        return {c["name"]: c["note"] for c in columns}

    assert "OWASP" in notes("csv")["answer"] and "OWASP" not in notes("parquet")["answer"]
    rounds = schema_document("csv")["tables"]["rounds"]["columns"]
    assert not any("OWASP" in c["note"] for c in rounds if c["type"] != "string")
