"""The README's set-up commands are the ones CI runs (issue 13: a venv inside the checkout).

Why: CI once installed into a Python elsewhere and never saw the newcomer's set-up fail.
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def readme_setup_commands() -> list[str]:
    """The lines of the README's first bash block under "## Set-up"."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text.split("## Set-up", 1)[1]
    block = re.search(r"```bash\n(.*?)```", section, re.S)
    assert block is not None, "the README's set-up has no bash block"
    return [line.split("#")[0].strip() for line in block.group(1).splitlines() if line.strip()]


def test_ci_runs_the_readme_commands_in_a_venv_inside_the_checkout() -> None:
    commands = readme_setup_commands()
    assert len(commands) == 2
    assert commands[0].startswith("python3 -m venv")
    assert ".venv" in commands[0] and "pip install -e '.[dev]'" in commands[0]
    assert commands[1] == "python -m pytest"
    ci = [line.strip() for line in (ROOT / ".ci" / "run").read_text().splitlines()]
    for command in commands:
        assert command in ci, f"CI does not run the README's {command!r}"


def test_the_venv_is_not_committed() -> None:
    assert ".venv/" in (ROOT / ".gitignore").read_text().splitlines()
