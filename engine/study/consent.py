"""The consent text a participant agrees to before the first game (DESIGN §15).

`study new` writes a template the researcher edits; the door shows it as plain markdown
(never as markup: it is outside text), after `safe_text` has removed escapes and controls.
"""

from __future__ import annotations

from pathlib import Path

from engine.file_limits import read_limited
from engine.study.errors import StudyError
from engine.text_safety import safe_text

CONSENT_NAME = "consent.md"
"""The consent file in the study folder."""

MAX_CONSENT_BYTES = 256 * 1024
"""Largest consent text read."""

CONSENT_TEMPLATE = """\
# {title}

Thank you for taking part. Please read this before you start.

- You will teach a computer agent a small game by playing it yourself, with the keyboard.
- After some games the program shows how the agent plays and may suggest what to show it
  next. At the end you answer a few short questions.
- It takes about 30 to 45 minutes. You can stop at any time and come back later with your
  code; everything you did is kept.
- What is stored: your games, the agent's results, your ratings and your answers, under a
  participant number. Not your name.
- Taking part is voluntary. You may stop at any time without giving a reason.

Researcher: replace this text with your approved consent wording and your contact details.

Press Enter if you agree to take part.
"""
"""The template `study new` writes (the researcher replaces it with the approved text)."""


def consent_template(title: str) -> str:
    """The consent template with the study's title as its heading (made safe)."""
    return CONSENT_TEMPLATE.format(title=" ".join(safe_text(title).split()))


def read_consent(path: Path) -> str:
    """The consent text, safe to show: UTF-8 (bad bytes replaced), controls removed."""
    try:
        raw = read_limited(path, MAX_CONSENT_BYTES)
    except FileNotFoundError as error:
        raise StudyError("is missing: write the consent text there", path=path) from error
    except OSError as error:
        raise StudyError(f"cannot be read ({error.strerror or error})", path=path) from error
    return safe_text(raw.decode("utf-8", errors="replace"))
