"""The published JSON Schema of the session file, generated from the pydantic models.

Researchers validate and load session files with their own tools (jsonschema, R, pandas); the
schema says what every key means without reading this code. It is generated, never written
by hand: pydantic gives the types, `schema_rules` adds every rule of the loader that a schema
can say (and the description lists what only the loader checks);
`python -m engine.session.schema --write` rewrites `schema/session.schema.json`
after a model changes (a test fails while the shipped file is stale), and `--check` only
compares. A wheel carries the file as `engine/schema/session.schema.json`.
"""

from __future__ import annotations

import argparse
import importlib.resources
import json
import sys
from pathlib import Path
from typing import Any

SCHEMA_FILE = "session.schema.json"
SCHEMA_PACKAGE = "engine.schema"
"""Where a wheel puts the schema file (pyproject `force-include`)."""

DIALECT = "https://json-schema.org/draft/2020-12/schema"


def checkout_schema_path() -> Path:
    """The shipped file in a source checkout: `<repo>/schema/session.schema.json`."""
    return Path(__file__).resolve().parents[2] / "schema" / SCHEMA_FILE


def session_json_schema() -> dict[str, Any]:
    """The schema of a session file as this code writes it (keys by alias, e.g. `return`)."""
    from engine.session.models import SCHEMA_VERSION, Session
    from engine.session.schema_rules import tighten

    schema = tighten(Session.model_json_schema(by_alias=True))
    return {
        "$schema": DIALECT,
        "$comment": (
            f"Session file, schema_version {SCHEMA_VERSION}. Generated from engine.session.models "
            "by `python -m engine.session.schema --write`; do not edit by hand."
        ),
        **schema,
    }


def schema_text() -> str:
    """The schema as the shipped file's text (2-space indent, trailing newline)."""
    return json.dumps(session_json_schema(), indent=2, ensure_ascii=False) + "\n"


def published_schema() -> dict[str, Any]:
    """The shipped schema: from the installed package first, else the source checkout."""
    try:
        resource = importlib.resources.files(SCHEMA_PACKAGE).joinpath(SCHEMA_FILE)
        if resource.is_file():
            return json.loads(resource.read_text(encoding="utf-8"))
    except (ModuleNotFoundError, FileNotFoundError, NotADirectoryError):
        pass
    return json.loads(checkout_schema_path().read_text(encoding="utf-8"))


def main(argv: list[str] | None = None) -> int:
    """Print the schema, or `--write` it to the checkout, or `--check` that it is current."""
    parser = argparse.ArgumentParser(
        prog="python -m engine.session.schema", description="The session file's JSON Schema."
    )
    action = parser.add_mutually_exclusive_group()
    action.add_argument("--write", action="store_true", help=f"rewrite schema/{SCHEMA_FILE}")
    action.add_argument("--check", action="store_true", help="exit 1 if the file is stale")
    args = parser.parse_args(argv)
    text = schema_text()
    path = checkout_schema_path()
    if args.write:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
        print(f"wrote {path}")
        return 0
    if args.check:
        current = path.is_file() and path.read_text(encoding="utf-8") == text
        print(f"{path} is {'current' if current else 'stale: run with --write'}")
        return 0 if current else 1
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
