"""The prompt: its content, its safe templating, and loading it from a built wheel."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from explanation_helpers import NAMES, make_context, world

from engine.explanation import build_manual, build_prompt, read_prompt
from engine.explanation.context import ExplanationContext
from engine.explanation.prompts import PromptNotFoundError

ROOT = Path(__file__).resolve().parents[3]


def test_prompt_follows_figure_2a_and_design() -> None:
    prompt = build_prompt(make_context())
    for name in NAMES:
        assert f"`{name}`" in prompt  # the feature list
        assert f"| {name} |" in prompt  # the table
    assert "| feature | mean | std | mean abs phi | rho | effect |" in prompt
    assert "| distance_to_goal | 0.0100 | 0.1000 | 0.1000 | -0.8100 | falls |" in prompt
    assert "# 1. The task manual" in prompt and "The monster" in prompt
    assert "10% chance" in prompt  # slip from the world
    assert "- win rate: 31.2%" in prompt and "- eaten by the monster: 41.0%" in prompt
    assert "- fell into a hole: 20.0%" in prompt and "- ran out of moves: 7.8%" in prompt
    assert "| 0 | 10.0% | -9.50 |" in prompt  # the earlier round
    assert "1. What does each feature mean" in prompt
    assert "3. What should the person change" in prompt
    assert "Be critical" in prompt
    assert "DIRECTION RULE" in prompt and "never from the sign of the mean" in prompt
    assert "DRAWN TOWARD" in prompt
    assert "Never advise the person to fail on purpose" in prompt
    for key in ('"markdown"', '"effects"', '"assessments"', '"recommendations"', '"importance"'):
        assert key in prompt
    assert "closer | farther | more_weight | less_weight" in prompt
    assert re.search(r"\$[A-Za-z_{]", prompt) is None  # nothing left unfilled


def test_manual_is_this_world() -> None:
    manual = build_manual(world(0.0))
    assert "S F M F" in manual and "H F F G" in manual
    assert "not slippery" in manual
    for words in ("1 point", "5 more points", "50 more points", "10 more points", "100 moves"):
        assert words in manual
    assert "(2,2)" not in manual  # the paper's world, not ours


def test_fixed_monster_start_in_words() -> None:
    from engine.world import WorldConfig

    manual = build_manual(WorldConfig(monster_start=10))
    assert "monster is on row 3, column 3" in manual


def test_history_numbers_follow_the_round() -> None:
    context = make_context(round_number=3)
    prompt = build_prompt(ExplanationContext(context.world, context.summary, context.evaluation, 3))
    assert "This is the first round" in prompt


def test_context_rejects_duplicates() -> None:
    context = make_context()
    with pytest.raises(ValueError, match="twice"):
        ExplanationContext(context.world, context.summary * 2, context.evaluation)


def test_read_prompt_errors() -> None:
    with pytest.raises(ValueError):
        read_prompt("../pyproject.toml")
    with pytest.raises(PromptNotFoundError):
        read_prompt("no-such-prompt.md")


def test_prompts_load_from_the_built_wheel(tmp_path: Path) -> None:
    """Build the wheel, unpack it, and load prompts with no checkout on sys.path."""
    build = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", str(ROOT), "-w", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert build.returncode == 0, build.stderr
    (wheel,) = tmp_path.glob("wumpus_tui-*.whl")
    site = tmp_path / "site"
    with zipfile.ZipFile(wheel) as archive:
        assert "engine/prompts/manual.md" in archive.namelist()
        assert "engine/schema/session.schema.json" in archive.namelist()  # issue 14
        archive.extractall(site)
    root = str(ROOT)
    script = (
        "import importlib.resources, json, os, sys\n"
        # The editable install's .pth puts the checkout on sys.path: take that entry off, and
        # only that one. A virtualenv inside the checkout (`python3 -m venv .venv`, the
        # README's set-up) has its site-packages under the checkout too, and must stay.
        f"sys.path[:] = [{str(site)!r}] + [p for p in sys.path"
        f" if not os.path.isdir(os.path.join(p, 'engine', 'session'))]\n"
        "from engine.explanation.prompts import read_prompt\n"
        "import engine\n"
        "files = importlib.resources.files('engine.prompts')\n"
        "print(json.dumps({'engine': engine.__file__, 'path': sys.path, 'files': str(files),"
        " 'manual': read_prompt('manual.md'), 'explanation': read_prompt('explanation.md')}))\n"
    )
    run = subprocess.run(
        [sys.executable, "-I", "-c", script],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
    )
    assert run.returncode == 0, run.stderr
    loaded = json.loads(run.stdout.strip().splitlines()[-1])
    assert loaded["engine"].startswith(str(site))
    assert root not in loaded["path"]  # the checkout itself is off the path
    assert not any(Path(p, "engine", "session").is_dir() for p in loaded["path"][1:])
    assert str(site / "engine" / "prompts") in loaded["files"]  # read from the package
    assert loaded["manual"] == (ROOT / "prompts" / "manual.md").read_text(encoding="utf-8")
    assert loaded["explanation"] == (ROOT / "prompts" / "explanation.md").read_text(
        encoding="utf-8"
    )


def test_import_does_not_load_the_sdks() -> None:
    script = (
        "import json, sys\nimport engine.explanation\n"
        "print(json.dumps(sorted(m for m in sys.modules if m.split('.')[0] in "
        "('openai', 'google', 'torch', 'shap', 'httpx', 'httpx2'))))"
    )
    run = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, check=True, timeout=120
    )
    assert json.loads(run.stdout.strip().splitlines()[-1]) == []
