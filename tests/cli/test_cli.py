"""The `wumpus-tui` command line (DESIGN §11): help, version, experiment, sessions, consistency."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import types
from pathlib import Path

import pytest

from wumpus_tui.cli import _version, main

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "sessions"


def test_help_and_version_answer_without_heavy_imports() -> None:
    code = (
        "import sys\n"
        "from wumpus_tui.cli import main\n"
        "for argv in (['--version'], ['--help'], ['experiment', '--help']):\n"
        "    try:\n"
        "        main(argv)\n"
        "    except SystemExit:\n"
        "        pass\n"
        "heavy = [m for m in ('torch', 'shap', 'textual', 'matplotlib', 'engine') "
        "if m in sys.modules]\n"
        "print('HEAVY', heavy)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=REPO
    ).stdout
    assert "wumpus-tui 0.1.0" in out
    assert "--sessions-dir" in out and "experiment" in out and "--plots" in out
    assert "HEAVY []" in out


def test_version_and_help_exit_zero(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--version"]) == 0
    assert main(["--help"]) == 0
    assert "consistency" in capsys.readouterr().out


def test_usage_errors_exit_two(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["frobnicate"]) == 2
    assert main(["experiment", "--condition", "loud"]) == 2
    assert main(["experiment", "--rounds", "-1"]) == 2
    err = capsys.readouterr().err
    assert "--rounds must be 0 or more" in err and "Traceback" not in err
    # CLI review: flags that would be silently ignored, or mean nothing, are refused.
    assert main(["experiment", "--exact", "--episodes", "50", "--rounds", "0"]) == 2
    assert "drop --episodes" in capsys.readouterr().err
    assert main(["experiment", "--plots", "", "--rounds", "0"]) == 2
    assert "needs a folder name" in capsys.readouterr().err
    assert main(["consistency", "any", "--runs", "1"]) == 2
    assert "agreement needs a pair" in capsys.readouterr().err


def test_an_explicit_explainer_wins_over_a_bad_environment(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("WUMPUS_TUI_EXPLAINER", "bogus")
    argv = ["experiment", "--explainer", "offline", "--slip", "0", "--rounds", "0"]
    assert main([*argv, "--episodes", "10"]) == 0
    capsys.readouterr()
    assert main(["experiment", "--slip", "0", "--rounds", "0", "--episodes", "10"]) != 0
    assert "WUMPUS_TUI_EXPLAINER" in capsys.readouterr().err


def test_bad_output_folders_and_negative_seeds_fail_before_the_run(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    """Review findings: a long run must not end in a typo; seeds s and -s were one run."""
    blocker = tmp_path / "a-file"
    blocker.write_text("x")
    assert main(["experiment", "--plots", str(blocker / "plots"), "--rounds", "0"]) == 2
    assert main(["experiment", "--sessions-dir", str(blocker / "s"), "--rounds", "0"]) == 2
    assert main(["experiment", "--seeds", "-1", "1", "--rounds", "0"]) == 2
    err = capsys.readouterr().err
    assert "--plots" in err and "--sessions-dir" in err and "seeds must be whole numbers" in err
    assert "Traceback" not in err


def test_experiment_json_prints_exactly_one_object(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["experiment", "--slip", "0", "0.2", "--rounds", "1", "--episodes", "20", "--json"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    data = json.loads(out)  # one object and nothing else
    assert set(data) == {"rows", "seconds", "version"} and data["seconds"] > 0
    assert data["version"] == _version()
    keys = {
        "slip",
        "round",
        "seed",
        "mean_return",
        "win_rate",
        "eaten_rate",
        "hole_rate",
        "timeout_rate",
        "episodes",
        "train_seconds",
        "condition",
        "learner",
        "sampling",
        "explainer",
        "fallbacks",
    }
    assert len(data["rows"]) == 4 and all(set(row) == keys for row in data["rows"])
    row = data["rows"][0]
    assert (row["condition"], row["learner"], row["sampling"]) == ("explained", "people", "uniform")
    assert (row["explainer"], row["fallbacks"]) == ("offline", 0)
    assert {(r["slip"], r["round"]) for r in data["rows"]} == {(0, 0), (0, 1), (0.2, 0), (0.2, 1)}


def test_experiment_table_with_seeds_files_and_plots(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = [
        "--sessions-dir",
        str(tmp_path / "s"),
        "experiment",
        "--slip",
        "0.1",
        "--rounds",
        "0",
        "--seeds",
        "0",
        "1",
        "--episodes",
        "20",
        "--plots",
        str(tmp_path / "p"),
    ]
    assert main(argv) == 0
    captured = capsys.readouterr()
    assert "slip 0.1" in captured.out and "round" in captured.out
    assert "95% interval" in captured.out and " [" in captured.out
    assert len(list((tmp_path / "s").glob("*.json"))) == 2
    assert (tmp_path / "p" / "shap_violins_slip_0.1.png").is_file()
    assert "done" in captured.err  # progress on stderr


def test_sessions_lists_examples_and_names_a_corrupt_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    shutil.copy(EXAMPLES / "example-two-rounds.json", tmp_path)
    (tmp_path / "broken.json").write_text('{"schema_version": 1, "id": ')
    assert main(["sessions", "--sessions-dir", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "example-two-rounds" in out and "Round 1" in out
    lines = out.splitlines()
    broken = next(i for i, line in enumerate(lines) if line.strip() == "broken.json")
    assert lines[broken + 1].strip().startswith("unreadable:")
    assert all(len(line) <= 80 for line in lines[1:])  # nothing wraps in 80 columns
    # The listed handle opens the session even when the file is not named after its id.
    shutil.copy(tmp_path / "example-two-rounds.json", tmp_path / "copy.json")
    assert main(["sessions", "--sessions-dir", str(tmp_path)]) == 0
    assert "  copy  (" in capsys.readouterr().out
    assert main(["consistency", "copy", "--runs", "2", "--sessions-dir", str(tmp_path)]) == 0
    capsys.readouterr()
    (tmp_path / "copy.json").unlink()
    odd = tmp_path / "alice.v2.json"  # a stem that is no session id: listed by its path
    shutil.copy(tmp_path / "example-two-rounds.json", odd)
    assert main(["sessions", "--sessions-dir", str(tmp_path)]) == 0
    assert f"  {odd}  (" in capsys.readouterr().out
    assert main(["consistency", str(odd), "--runs", "2"]) == 0
    capsys.readouterr()
    odd.unlink()
    assert main(["--sessions-dir", str(tmp_path), "sessions", "--json"]) == 0
    listing = json.loads(capsys.readouterr().out)["sessions"]
    assert {e["file"] for e in listing} == {"example-two-rounds.json", "broken.json"}
    assert next(e for e in listing if e["file"] == "broken.json")["error"]


@pytest.fixture
def fake_app(monkeypatch: pytest.MonkeyPatch) -> list[tuple]:
    """Replace the TUI with a recorder, so tests see whether (and how) it was started."""
    calls: list[tuple] = []
    module = types.ModuleType("wumpus_tui.factory")
    module.run_app = lambda *args: calls.append(args) or 0  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "wumpus_tui.factory", module)
    return calls


def test_session_on_a_missing_file_fails_without_starting_the_tui(
    tmp_path: Path, fake_app: list[tuple], capsys: pytest.CaptureFixture[str]
) -> None:
    missing = tmp_path / "nope.json"
    assert main(["--session", str(missing)]) == 1
    err = capsys.readouterr().err
    assert str(missing) in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert "wumpus-tui sessions" in err  # where to look for the right id (issue 13)
    assert main(["--sessions-dir", str(tmp_path), "--session", "nonexistent"]) == 1
    err = capsys.readouterr().err
    assert "'nonexistent'" in err and "run: wumpus-tui sessions" in err
    bad = tmp_path / "bad.json"
    bad.write_text("not json")
    assert main(["--session", str(bad)]) == 1
    assert str(bad) in capsys.readouterr().err
    assert fake_app == []


def test_session_on_a_good_file_starts_the_tui(tmp_path: Path, fake_app: list[tuple]) -> None:
    path = EXAMPLES / "example-slip-0.json"
    assert main(["--sessions-dir", str(tmp_path), "--session", str(path)]) == 0
    assert len(fake_app) == 1
    sessions_dir, session, settings = fake_app[0]
    assert sessions_dir == tmp_path and session == str(path) and settings.explainer == "offline"


def test_consistency_on_an_example_session(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["consistency", "example-two-rounds", "--sessions-dir", str(EXAMPLES), "--runs", "3"]
    assert main([*argv, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["runs"] == 3 and data["round"] == 1 and data["backend"] == "offline"
    assert data["mean_pairwise_jaccard"] == 1.0  # the offline explainer is deterministic
    assert main(argv) == 0
    assert "Jaccard" in capsys.readouterr().out


def test_consistency_on_an_untrained_session_is_a_clear_failure(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["consistency", str(EXAMPLES / "example-slip-0.json")]) == 1
    assert "no round with Shapley values" in capsys.readouterr().err


def test_experiment_compares_conditions_and_learners(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["experiment", "--slip", "0", "--rounds", "1", "--seeds", "0", "1", "--exact"]
    argv += ["--condition", "explained", "none", "--learner", "paper"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "condition explained" in out and "condition none" in out and "learner paper" in out
    assert "Win rate explained − none, paired by seed" in out
    assert "Round 1, averaged over the slip levels" in out


@pytest.mark.parametrize(
    ("flag", "value"), [("--failure-weight", "-1"), ("--recency-weight", "1e9")]
)
def test_experiment_refuses_bad_weights(
    flag: str, value: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["experiment", flag, value]) == 2
    assert flag in capsys.readouterr().err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--workers", "0"], "--workers must be 1 or more, got 0"),
        (["--episodes", "0"], "--episodes must be 1 or more, got 0"),
        (["--episodes", "10000000"], "--episodes must be 1000000 or fewer"),
        (["--slip", "0", "2"], "--slip must be between 0 and 1, got [0.0, 2.0]"),
        (["--seed", "-1"], "--seed must be whole numbers 0 or more"),
        (["--seeds", "0", "-2"], "--seeds must be whole numbers 0 or more"),
    ],
)
def test_experiment_settings_errors_name_the_flag(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    """Issue 15: `ExperimentSettings` checks itself; the CLI says its error with the flag."""
    assert main(["experiment", *argv, "--rounds", "0"]) == 2
    err = capsys.readouterr().err
    assert f"wumpus-tui: error: {message}" in err and "Traceback" not in err
