"""Session file bytes ↔ `Session`: parse, migrate and validate; encode, redact and re-check.

Every way a file can be wrong (empty, cut off, not JSON, not an object, too new, wrong
types, impossible cells) becomes one `SessionError` naming the file, so callers handle one
exception; and nothing is written that would not load back.
"""

from __future__ import annotations

import codecs
import json
import re
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from engine.file_limits import MAX_SESSION_FILE_BYTES, FileTooLarge
from engine.session.errors import SessionError, SessionSaveError, printable
from engine.session.migration import migrate
from engine.session.models import Session
from engine.session.redaction import redact_secrets
from engine.session.validation import demonstration_problem, to_session_error
from engine.text_safety import holds_lone_surrogate

_SURROGATE_ESCAPE = re.compile(r"\\u[dD][89a-fA-F][0-9a-fA-F]{2}")

_WIDE_MARKS = (codecs.BOM_UTF32_LE, codecs.BOM_UTF32_BE, codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE)
"""Byte order marks of UTF-32 and UTF-16 (UTF-32 LE first: it begins like UTF-16 LE's)."""

_WIDE_STARTS = {pair for ch in b"{[ \t\r\n" for pair in (bytes([ch, 0]), bytes([0, ch]))}
"""How a JSON document without a byte order mark begins in UTF-16 (little or big end)."""


class _RepeatedKey(ValueError):
    """A JSON object names the same key twice."""

    def __init__(self, key: str) -> None:
        super().__init__(key)
        self.key = key


def _unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    """`json.loads`' object hook: the object, or `_RepeatedKey` for a key given twice.

    Why: JSON parsers keep the last of two equal keys silently, so a file can hold a value
    that a reader (a person, another tool) sees and this program never uses.
    """
    result = dict(pairs)
    if len(result) != len(pairs):
        seen: set[str] = set()
        for key, _ in pairs:
            if key in seen:
                raise _RepeatedKey(key)
            seen.add(key)
    return result


def _text_of(data: bytes, path: Path | str | None) -> str:
    """The file's bytes as text: UTF-8 (a leading byte order mark, as Notepad writes it,
    is dropped); UTF-16 and UTF-32 are refused by name, other bytes by position."""
    if data.startswith(codecs.BOM_UTF8):
        data = data[len(codecs.BOM_UTF8) :]
    # Without a mark, UTF-16 shows as a JSON document's first character beside a zero byte.
    wide = data.startswith(_WIDE_MARKS) or data[:2] in _WIDE_STARTS
    if wide:
        raise SessionError(
            "the file is UTF-16 or UTF-32 text, not UTF-8: open it in an editor and save it "
            "again as UTF-8",
            path=path,
        )
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise SessionError(
            f"the file is not UTF-8 text (byte {error.start + 1} cannot be read as UTF-8)",
            path=path,
        ) from error


def decode_session(data: bytes, path: Path | str | None = None) -> Session:
    """The `Session` in a file's bytes (migrated if older), or `SessionError` saying why not."""
    text = _text_of(data, path)
    if not text.strip():
        raise SessionError("the file is empty", path=path)
    try:
        raw = json.loads(text, object_pairs_hook=_unique_keys)
    except _RepeatedKey as error:
        raise SessionError(
            f"the key {printable(repr(error.key))} appears twice in one object; each field "
            "may be given once",
            path=path,
        ) from None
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
        session = Session.model_validate(raw)
    except ValidationError as error:
        raise to_session_error(error, path) from error
    except RecursionError as error:
        raise SessionError("the file's JSON is nested far too deeply", path=path) from error
    problem = demonstration_problem(session)
    if problem is not None:  # a game its own world could not have played
        raise SessionError(problem[1], path=path, field=problem[0])
    return session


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
