"""Session ids: made safely from the names people type, and checked wherever one comes in.

An id becomes a file name in the sessions folder, so whatever a user types (`../../etc/x`,
control characters, an absolute path, a thousand characters) must never name a file outside
that folder; ids are therefore a small alphabet with a length limit, checked, not cleaned.
"""

from __future__ import annotations

import re
import secrets
import unicodedata

from engine.session.errors import SessionError

SESSION_ID_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_-]{0,99}$")
"""Letters, digits, '-' and '_', starting with a letter or digit, at most 100 characters."""

SLUG_LENGTH = 40
"""Longest slug kept from a name (the id adds '-' and 6 hex digits)."""


def slugify(name: str) -> str:
    """A lowercase ASCII slug of `name` ('Älice's 1st try!' → 'alice-s-1st-try'), or 'session'."""
    ascii_name = unicodedata.normalize("NFKD", name).encode("ascii", "ignore").decode("ascii")
    slug = re.sub(r"[^a-z0-9]+", "-", ascii_name.lower()).strip("-")
    return slug[:SLUG_LENGTH].rstrip("-") or "session"


def make_session_id(name: str) -> str:
    """A fresh id from a session's name: its slug plus a random suffix ('alice-3f9a1c')."""
    return f"{slugify(name)}-{secrets.token_hex(3)}"


def is_session_id(text: str) -> bool:
    """True if `text` is a well-formed session id."""
    return SESSION_ID_PATTERN.fullmatch(text) is not None


def check_session_id(text: str) -> str:
    """Return `text` if it is a well-formed session id, else raise `SessionError` saying why."""
    if not isinstance(text, str) or not is_session_id(text):
        shown = repr(text) if len(repr(text)) <= 60 else repr(text)[:57] + "..."
        raise SessionError(
            f"{shown} is not a session id (ids are letters, digits, '-' and '_', "
            "at most 100 characters, e.g. 'alice-3f9a1c')"
        )
    return text


SESSION_NAME_CHARS = 200
"""Longest session name kept (a longer one keeps its first this many characters)."""


def clean_name(name: str) -> str:
    """A session name fit to store and show: control characters removed, spaces trimmed."""
    spaced = "".join(" " if ch.isspace() else ch for ch in name)
    kept = "".join(ch for ch in spaced if unicodedata.category(ch)[0] != "C")
    return " ".join(kept.split())[:SESSION_NAME_CHARS] or "Untitled session"
