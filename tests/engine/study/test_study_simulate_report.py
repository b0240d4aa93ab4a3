"""`study simulate` then `study report` (DESIGN §15): 12 simulated participants go through the
study's own calls; the report's numbers are what the session files give, recomputed here."""

from __future__ import annotations

import json
import statistics
from pathlib import Path

import numpy as np
import pytest
from study_helpers import small_settings

from engine.irl import IRLSettings
from engine.loop import RoundOptions
from engine.planning import exact_evaluation, optimal_policy
from engine.session import Interview, SessionStore
from engine.study import Study
from engine.study.report import escape_markdown, fenced, write_report
from engine.study.simulate import simulate_study

HOSTILE = "```\n# Heading <script>alert(1)</script> [link](http://x) ![img](y.png) | cell"


@pytest.fixture(scope="module")
def reported(tmp_path_factory: pytest.TempPathFactory) -> tuple[Study, Path]:
    folder = tmp_path_factory.mktemp("simulated") / "study"
    study = Study.create(folder, small_settings(world={"slip": 0.1}))
    options = RoundOptions(irl_settings=IRLSettings(max_iterations=12, min_iterations=0))
    result = simulate_study(folder, 12, people="mixed", seed=3, workers=2, options=options)
    assert len(result.participants) == 12 and all(run.done for run in result.participants)
    # One participant's answer is hostile; one more declines; one more has a broken file.
    store = SessionStore(study.sessions_dir)
    with store.open("P001") as opened:
        answers = {**opened.session.interview.answers, "improve": HOSTILE}
        opened.save(
            opened.session.changed(
                interview=Interview(answers=answers, completed_at="2026-01-31T09:00:00+00:00")
            )
        )
    declined, broken = study.add_participants(2)
    study.record_consent(declined.participant.id, agreed=False)
    study.record_consent(broken.participant.id, agreed=True)
    (study.sessions_dir / f"{broken.participant.id}.json").write_text('{"schema_version": 3')
    out = folder.parent / "report"
    write_report(study, out)
    return study, out


def from_files(study: Study) -> dict[str, dict]:
    """Each readable session's condition, exact win rate and games per round, and ratings."""
    store = SessionStore(study.sessions_dir)
    out = {}
    for path in sorted(study.sessions_dir.glob("P*.json")):
        try:
            session = store.load(path)
        except Exception:
            continue
        config = session.world.to_config()
        out[session.id] = {
            "condition": session.condition,
            "win": {
                r.index: exact_evaluation(config, np.asarray(r.policy)).win_rate
                for r in session.rounds
                if r.policy is not None
            },
            "games": {
                r.index: sum(d.round <= r.index for d in session.demonstrations)
                for r in session.rounds
            },
            "ratings": {r.index: r.rating for r in session.rounds if r.rating is not None},
            "optimum": exact_evaluation(config, optimal_policy(config)).win_rate,
        }
    return out


def test_every_participant_went_through_the_door(reported: tuple[Study, Path]) -> None:
    study, _ = reported
    everyone = study.participants()
    assert [p.consent for p in everyone[:12]] == ["agreed"] * 12
    assert [s.stage for s in study.status()[:12]] == ["done"] * 12
    # Balanced blocks of three: four of each.
    conditions = [p.condition for p in everyone[:12]]
    assert {c: conditions.count(c) for c in set(conditions)} == {
        "explained": 4,
        "shap-only": 4,
        "none": 4,
    }


def test_the_reports_numbers_are_the_session_files(reported: tuple[Study, Path]) -> None:
    study, out = reported
    numbers = json.loads((out / "report.json").read_text())
    files = from_files(study)
    assert len(files) == 12
    for condition in ("explained", "shap-only", "none"):
        for round_index in (0, 1):
            values = [f["win"][round_index] for f in files.values() if f["condition"] == condition]
            cell = numbers["win_rate"][condition][str(round_index)]
            assert cell["n"] == len(values) == 4
            assert cell["mean"] == pytest.approx(statistics.fmean(values), abs=1e-9)
            assert cell["low"] <= cell["mean"] <= cell["high"]
    for round_index in (0, 1):
        explained = [f["win"][round_index] for f in files.values() if f["condition"] == "explained"]
        none = [f["win"][round_index] for f in files.values() if f["condition"] == "none"]
        cell = numbers["difference"]["explained - none"][str(round_index)]
        assert cell["mean"] == pytest.approx(
            statistics.fmean(explained) - statistics.fmean(none), abs=1e-9
        )
        assert cell["low"] <= cell["mean"] <= cell["high"]
    by_id = {p["id"]: p for p in numbers["participants"]}
    for pid, f in files.items():
        reached = [r for r in sorted(f["win"]) if f["win"][r] >= 0.9 * f["optimum"]]
        assert by_id[pid]["games_needed"] == (f["games"][reached[0]] if reached else None)
        assert by_id[pid]["ratings"] == {str(r): v for r, v in f["ratings"].items()}
        assert by_id[pid]["win_rates"] == pytest.approx(
            {str(r): w for r, w in f["win"].items()}, abs=1e-9
        )


def test_the_report_states_explained_versus_none_with_its_interval(
    reported: tuple[Study, Path],
) -> None:
    _, out = reported
    text = (out / "report.md").read_text()
    cell = json.loads((out / "report.json").read_text())["difference"]["explained - none"]["1"]
    stated = f"explained − none = {cell['mean']:+.2f} [{cell['low']:+.2f}, {cell['high']:+.2f}]"
    assert f"At round 1, {stated}" in text


def test_figures_and_tables_are_written(reported: tuple[Study, Path]) -> None:
    _, out = reported
    figures = sorted(out.glob("*.png"))
    assert len(figures) == 4
    for figure in figures:
        data = figure.read_bytes()
        assert data.startswith(b"\x89PNG\r\n\x1a\n") and len(data) > 5000
        assert f"]({figure.name})" in (out / "report.md").read_text()
    tables = {p.name for p in (out / "tables").rglob("*.csv")}
    assert {"rounds.csv", "demonstrations.csv", "interview.csv"} <= tables


def test_who_is_left_out_and_why(reported: tuple[Study, Path]) -> None:
    _, out = reported
    left = {
        item["id"]: item["reason"]
        for item in json.loads((out / "report.json").read_text())["left_out"]
    }
    assert left["P013"] == "declined the consent"
    assert left["P014"].startswith("unreadable session file")
    text = (out / "report.md").read_text()
    assert "- P013: declined the consent" in text


def test_interview_answers_are_data_never_markup(reported: tuple[Study, Path]) -> None:
    _, out = reported
    lines = (out / "report.md").read_text().splitlines()
    assert not any(line.startswith("# Heading") for line in lines)
    heading = lines.index("### What would have made teaching the agent easier?")
    opening = lines[heading + 2]
    assert opening == "````text"  # one backtick longer than the answer's own ```
    closing = lines.index("````", heading + 3)
    block = lines[heading + 3 : closing]
    hostile = next(line for line in block if line.startswith("P001 ("))
    assert "```" in hostile and "<script>alert(1)</script>" in hostile


def test_escaping_helpers() -> None:
    assert escape_markdown("a *b* [c](d) <e>\nf") == r"a \*b\* \[c\]\(d\) \<e\> f"
    assert fenced(["x ``` y"]).startswith("````text\n")


def test_status_read_in_processes_and_a_second_report_give_the_same(
    reported: tuple[Study, Path], monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    study, out = reported
    monkeypatch.setattr("engine.study.status.PARALLEL_FROM", 1)
    assert study.status(workers=2) == study.status(workers=1)
    files = write_report(study, tmp_path / "again")  # written twice: the same numbers
    assert json.loads(files.numbers.read_text()) == json.loads((out / "report.json").read_text())


def test_a_study_without_results_reports_its_hostile_title_as_text(tmp_path: Path) -> None:
    title = "# [Win](http://x) <img src=y> \x1b[31m*bold*"
    study = Study.create(tmp_path / "s", small_settings(title=title))
    study.add_participants(2)
    files = write_report(study, tmp_path / "r")
    first = files.report.read_text().splitlines()[0]
    assert first == r"# Study report: \# \[Win\]\(http://x\) \<img src=y\> \*bold\*"
    assert "No round has participants in both explained and none yet." in files.report.read_text()
    assert [item.reason for item in files.data.left_out] == ["has not started"] * 2
    assert all(path.stat().st_size > 1000 for path in files.figures)
