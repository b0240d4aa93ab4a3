"""Session file bytes ↔ `Session`: parse, migrate and validate; encode, redact and re-check.

Every way a file can be wrong (empty, cut off, not JSON, not an object, too new, wrong
types, impossible cells) becomes one `SessionError` naming the file, so callers handle one
exception; and nothing is written that would not load back.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

from pydantic import ValidationError

from engine.file_limits import MAX_SESSION_FILE_BYTES, FileTooLarge
from engine.session.errors import SessionError, SessionSaveError
from engine.session.migration import migrate
from engine.session.models import Session
from engine.session.redaction import redact_secrets
from engine.session.validation import to_session_error
from engine.text_safety import holds_lone_surrogate

_SURROGATE_ESCAPE = re.compile(r"\\u[dD][89a-fA-F][0-9a-fA-F]{2}")


def decode_session(data: bytes, path: Path | str | None = None) -> Session:
    """The `Session` in a file's bytes (migrated if older), or `SessionError` saying why not."""
    if not data.strip():
        raise SessionError("the file is empty", path=path)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise SessionError(
            f"the file is not UTF-8 text (bad byte at position {error.start})", path=path
        ) from error
    try:
        raw = json.loads(text)
    except json.JSONDecodeError as error:
        if error.pos >= len(text.rstrip()):
            problem = "the file ends too early (it may have been cut off while it was written)"
        else:
            problem = (
                f"the file is not valid JSON (line {error.lineno}, column {error.colno}: "
                f"{error.msg})"
            )
        raise SessionError(problem, path=path) from error
    except RecursionError as error:
        raise SessionError("the file's JSON is nested far too deeply", path=path) from error
    except ValueError as error:  # issue 7: an integer of more than 4300 digits
        raise SessionError(
            "the file holds a number far too long to read (over 4300 digits)", path=path
        ) from error
    if _SURROGATE_ESCAPE.search(text) and holds_lone_surrogate(raw):
        raise SessionError(
            "the file holds text that is not valid Unicode (a lone surrogate \\udXXX escape)",
            path=path,
        )
    if not isinstance(raw, dict):
        kind = {list: "an array", str: "a string", bool: "true/false", type(None): "null"}.get(
            type(raw), "a number"
        )
        raise SessionError(
            f"the file holds {kind}, not a session (a JSON object with named fields)", path=path
        )
    raw = migrate(raw, path)
    try:
        return Session.model_validate(raw)
    except ValidationError as error:
        raise to_session_error(error, path) from error
    except RecursionError as error:
        raise SessionError("the file's JSON is nested far too deeply", path=path) from error


def encode_session(session: Session, path: Path | str | None = None) -> bytes:
    """The bytes to write for `session`: secrets redacted, and checked to load back.

    Sessions are frozen, but freezing covers attributes, not the lists they hold: a list
    changed in place (or a `model_copy(update=...)`, which skips validation) is never
    checked. Loading the bytes back refuses such a session before it can replace a good
    file. The app's writer saves in a thread, so this check never stalls the screen.
    """
    data = redact_secrets(session.to_json_bytes())
    if len(data) > MAX_SESSION_FILE_BYTES:  # issue 12: never write what would not be read
        too_large = FileTooLarge(path or "session", len(data), MAX_SESSION_FILE_BYTES)
        raise SessionSaveError(
            "the session is too large",
            path=path,
            message=(
                f"Not saved: the session would be {too_large.strerror.removeprefix('too large: ')}"
                ". The file on disk was not changed."
            ),
        )
    try:
        decode_session(data, path)
    except SessionError as error:
        field = f"{error.field}: " if error.field else ""
        raise SessionSaveError(
            "the session is not valid",
            path=path,
            message=(
                f"Not saved, because the session is not valid ({field}{error.problem}). "
                "The file on disk was not changed."
            ),
        ) from error
    return data
