"""The published JSON Schema (issue 14): current with the models, and every example session
file valid against it with `jsonschema` (what a researcher's own tools would run)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import jsonschema
import pytest

from engine.session import SessionStore
from engine.session.schema import (
    checkout_schema_path,
    main,
    published_schema,
    schema_text,
    session_json_schema,
)

ROOT = Path(__file__).resolve().parents[3]
EXAMPLES = sorted((ROOT / "sessions").glob("*.json"))


def test_the_shipped_schema_is_current() -> None:
    shipped = checkout_schema_path().read_text(encoding="utf-8")
    assert shipped == schema_text(), "stale: run `python -m engine.session.schema --write`"
    assert published_schema() == session_json_schema()


def test_the_schema_is_a_valid_draft_2020_12_schema() -> None:
    schema = published_schema()
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    jsonschema.Draft202012Validator.check_schema(schema)
    # Keys are the file's (aliases), documented from the models' docstrings.
    demonstration = schema["$defs"]["Demonstration"]["properties"]
    assert "return" in demonstration
    assert schema["properties"]["schema_version"]["description"]


def test_there_are_examples_to_validate() -> None:
    assert len(EXAMPLES) >= 4


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda path: path.name)
def test_every_example_session_validates(path: Path) -> None:
    validator = jsonschema.Draft202012Validator(published_schema())
    errors = sorted(validator.iter_errors(json.loads(path.read_text(encoding="utf-8"))), key=str)
    assert not errors, "\n".join(f"{list(e.absolute_path)}: {e.message}" for e in errors[:5])


def test_a_fresh_session_file_validates_and_a_stray_key_does_not(tmp_path: Path) -> None:
    with SessionStore(tmp_path).create("Ada") as handle:
        path = handle.path
    data = json.loads(path.read_text(encoding="utf-8"))
    validator = jsonschema.Draft202012Validator(published_schema())
    validator.validate(data)
    data["world"]["speed"] = 3
    with pytest.raises(jsonschema.ValidationError, match="speed"):
        validator.validate(data)


def test_the_generator_checks_and_prints(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--check"]) == 0
    assert "is current" in capsys.readouterr().out
    assert main([]) == 0
    assert json.loads(capsys.readouterr().out) == session_json_schema()


def test_the_generator_runs_as_a_module() -> None:
    run = subprocess.run(
        [sys.executable, "-m", "engine.session.schema", "--check"],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=ROOT,
    )
    assert run.returncode == 0, run.stdout + run.stderr
