"""`wumpus-tui study new|add|status|simulate|report` (DESIGN §15) from the command line."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from engine.session import LoopSettings
from engine.study import Study, StudySettings
from wumpus_tui.cli import main

REPO = Path(__file__).resolve().parents[2]


def test_study_help_imports_no_engine() -> None:
    code = (
        "import sys\n"
        "from wumpus_tui.cli import main\n"
        "for action in ('new', 'add', 'join', 'serve', 'status', 'simulate', 'report'):\n"
        "    main(['study', action, '--help'])\n"
        "main(['study', '--help'])\n"
        "heavy = [m for m in ('torch', 'shap', 'textual', 'matplotlib', 'engine', 'pydantic') "
        "if m in sys.modules]\n"
        "print('HEAVY', heavy)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=REPO
    ).stdout
    assert "HEAVY []" in out
    assert "--participants" in out and "--max-participants" in out and "--people" in out


def test_new_makes_the_folder_and_says_what_next(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "study"
    title = "Care \x1b]0;pwned\x07 homes"
    assert main(["study", "new", str(folder), "--title", title, "--slip", "0.1"]) == 0
    out = capsys.readouterr().out
    assert "\x1b" not in out and "\x07" not in out
    assert f"wumpus-tui study add {folder} --participants" in out
    settings = Study.open(folder).settings
    assert settings.world.slip == 0.1 and settings.title == "Care  homes"
    assert main(["study", "new", str(folder)]) == 1  # already a study
    assert "already holds a study" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("argv", "flag"),
    [
        (["--map", "4x5"], "--map"),
        (["--slip", "1.5"], "--slip"),
        (["--conditions", "loud"], "--conditions"),
        (["--max-rounds", "-1"], "--max-rounds"),
        (["--conditions", "none", "none"], "--conditions"),
    ],
)
def test_new_names_the_flag_it_refuses(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], flag: str
) -> None:
    assert main(["study", "new", str(tmp_path / "s"), *argv]) == 2
    assert flag in capsys.readouterr().err
    assert not (tmp_path / "s" / "study.toml").exists()


def test_add_prints_codes_once_and_status_lists_them(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "s"
    assert main(["study", "new", str(folder), "--conditions", "explained", "none"]) == 0
    capsys.readouterr()
    assert main(["study", "add", str(folder), "--participants", "3", "--json"]) == 0
    added = json.loads(capsys.readouterr().out)["participants"]
    assert [p["id"] for p in added] == ["P001", "P002", "P003"]
    assert all(len(p["code"]) == 9 for p in added)
    assert main(["study", "add", str(folder), "--participants", "1", "--condition", "none"]) == 0
    table = capsys.readouterr().out
    assert "P004" in table and "none" in table
    assert (
        main(["study", "add", str(folder), "--participants", "1", "--condition", "shap-only"]) == 2
    )
    assert "--condition" in capsys.readouterr().err
    assert main(["study", "status", str(folder), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["participants"]
    assert [(r["id"], r["stage"], r["assigned"]) for r in rows][-1] == (
        "P004",
        "not started",
        "chosen",
    )
    assert main(["study", "status", str(folder)]) == 0
    assert "not started" in capsys.readouterr().out
    for path in folder.rglob("*"):
        if path.is_file():
            assert not any(p["code"].encode() in path.read_bytes() for p in added)


def test_a_corrupt_participants_file_is_named(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "s"
    assert main(["study", "new", str(folder)]) == 0
    (folder / "participants.json").write_text("[")
    assert main(["study", "status", str(folder)]) == 1
    assert "participants.json" in capsys.readouterr().err
    assert (folder / "participants.json").read_text() == "["


def test_simulate_then_report(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    folder = tmp_path / "s"
    loop = LoopSettings(
        initial_demonstrations=3, corrective_demonstrations=2, sampled_demonstrations=1, episodes=20
    )
    Study.create(folder, StudySettings(conditions=("explained", "none"), loop=loop, max_rounds=0))
    argv = ["study", "simulate", str(folder), "--participants", "2", "--people", "clumsy"]
    assert main([*argv, "--workers", "1"]) == 0
    out = capsys.readouterr().out
    assert "P001" in out and "P002" in out and "Simulated 2 participants" in out
    assert main(["study", "report", str(folder), "--out", str(tmp_path / "r")]) == 0
    out = capsys.readouterr().out
    assert "report.md" in out and "At round 0, explained − none" in out
    assert (tmp_path / "r" / "report.md").is_file()
