"""`study report` (DESIGN §15): `report.md` with its PNG figures, `report.json` with the same
numbers, and the export's CSV tables beside them (`tables/`), for a finished study or one
in progress.

Everything from outside (the title, interview answers, file problems) is written as data:
markdown punctuation escaped in running text, answers inside a fenced block longer than any
run of backticks they hold, so no answer can become a link, an image, HTML or a heading.
"""

from __future__ import annotations

import inspect
import json
import re
from dataclasses import dataclass
from pathlib import Path

from engine.demonstrations import now_iso
from engine.loop.intervals import Interval, bootstrap_interval
from engine.session.models import INTERVIEW_QUESTIONS
from engine.study.errors import StudyError
from engine.study.report_data import (
    EXPLANATION_QUESTIONS,
    NEEDED_SHARE,
    ReportData,
    report_data,
    stored_policies,
)
from engine.study.report_figures import write_figures
from engine.study.study import Study
from engine.text_safety import safe_line

_MARKDOWN_SPECIAL = re.compile(r"([\\`*_{}\[\]()#+\-.!|<>~&])")


def escape_markdown(text: str) -> str:
    """`text` on one line with every markdown and HTML special character escaped."""
    return _MARKDOWN_SPECIAL.sub(r"\\\1", safe_line(text))


def fenced(lines: list[str]) -> str:
    """A fenced code block holding `lines` as they are (the fence outlasts their backticks)."""
    longest = max((len(run) for line in lines for run in re.findall(r"`+", line)), default=0)
    fence = "`" * max(3, longest + 1)
    return "\n".join([f"{fence}text", *lines, fence])


@dataclass(frozen=True)
class ReportFiles:
    """What `write_report` wrote."""

    report: Path
    numbers: Path
    figures: tuple[Path, ...]
    tables: tuple[Path, ...]
    data: ReportData


def _rate(found: Interval | None) -> str:
    if found is None:
        return "-"
    return f"{found.mean:.2f} [{found.low:.2f}, {found.high:.2f}] (n={found.n})"


def _signed(found: Interval) -> str:
    return f"{found.mean:+.2f} [{found.low:+.2f}, {found.high:+.2f}]"


def _table(header: list[str], rows: list[list[str]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return lines


def difference_sentence(data: ReportData) -> str:
    """The headline comparison: explained − none (or the first pair) at the last round
    both arms reached, with its interval, and whether the interval lies above 0."""
    pairs = data.pairs()
    if not pairs:
        return "The study has one condition: there is no difference to state."
    first, second = pairs[0]
    for round_index in reversed(data.rounds):
        found = data.difference(first, second, round_index)
        if found is None:
            continue
        a = len(data.win_rates(first, round_index))
        b = len(data.win_rates(second, round_index))
        verdict = (
            "is a single point: too few participants for an interval"
            if min(a, b) < 2
            else "lies above 0"
            if found.low > 0
            else "lies below 0"
            if found.high < 0
            else "includes 0: no difference shown yet"
        )
        return (
            f"At round {round_index}, {first} − {second} = {_signed(found)} "
            f"(win rate, {a} vs {b} participants; 95% bootstrap interval, which {verdict})."
        )
    return f"No round has participants in both {first} and {second} yet."


def report_markdown(data: ReportData, figures: dict[str, Path], tables: list[str]) -> str:
    """The text of `report.md` (`tables`: the table files, relative to the report)."""
    rounds = data.rounds
    counts = {c: sum(p.condition == c for p in data.participants) for c in data.conditions}
    lines = [
        f"# Study report: {escape_markdown(data.title)}",
        "",
        f"Written {now_iso()}. Participants with at least one trained round: "
        + ", ".join(f"{c} {n}" for c, n in counts.items())
        + f"; left out: {len(data.left_out)}. The optimum (the best policy, exactly) wins "
        f"{data.optimum:.2f}.",
        "",
        "## Explained versus none",
        "",
        difference_sentence(data),
        "",
        "## The agent's exact win rate by condition and round",
        "",
        "Mean [95% bootstrap interval over participants] (n participants); each round's "
        "stored policy evaluated exactly.",
        "",
        *_table(
            ["round", *data.conditions],
            [[str(r), *(_rate(data.win_rate(c, r)) for c in data.conditions)] for r in rounds],
        ),
        "",
        f"![Win rate by condition and round]({figures['win_rate'].name})",
        "",
        "## Differences between conditions",
        "",
        "Difference of mean win rates [95% bootstrap interval, the arms resampled apart].",
        "",
    ]
    pairs = data.pairs()
    lines += _table(
        ["round", *(f"{a} − {b}" for a, b in pairs)],
        [
            [
                str(r),
                *(
                    _signed(found) if (found := data.difference(a, b, r)) is not None else "-"
                    for a, b in pairs
                ),
            ]
            for r in rounds
        ],
    )
    lines += ["", f"![Differences between conditions]({figures['difference'].name})", ""]
    lines += [
        "## Games each participant needed",
        "",
        f"Games given until the agent first won {NEEDED_SHARE:.0%} of the optimum.",
        "",
    ]
    rows = []
    for condition in data.conditions:
        reached, missing = data.games_needed(condition)
        found = bootstrap_interval(reached) if reached else None
        cell = (
            "-"
            if found is None
            else f"{found.mean:.1f} [{found.low:.1f}, {found.high:.1f}] (n={found.n})"
        )
        rows.append([condition, cell, str(missing)])
    lines += _table(["condition", "games needed", "not there yet"], rows)
    lines += ["", "| participant | condition | games needed |", "|---|---|---|"]
    lines += [
        f"| {p.id} | {p.condition} | {p.games_needed if p.games_needed is not None else '-'} |"
        for p in data.participants
    ]
    lines += ["", f"![Games each participant needed]({figures['games'].name})", ""]
    lines += _ratings(data, rounds)
    lines += [f"![Ratings by condition]({figures['ratings'].name})", ""]
    lines += _interview(data)
    lines += ["## Participants left out", ""]
    if data.left_out:
        lines += [
            f"- {escape_markdown(item.id)}: {escape_markdown(item.reason)}"
            for item in data.left_out
        ]
    else:
        lines.append("Nobody.")
    lines += ["", "## Tables", ""]
    lines += [f"- `{name}`" for name in tables]
    lines += ["- `report.json`: the numbers of this report", ""]
    return "\n".join(lines)


def _ratings(data: ReportData, rounds: list[int]) -> list[str]:
    lines = [
        "## Ratings",
        "",
        "Perceived success: each round's 1-7 rating, mean [95% interval] (n).",
        "",
    ]

    def cell(values: list[int]) -> str:
        return _rate(bootstrap_interval(values)) if values else "-"

    lines += _table(
        ["round", *data.conditions],
        [[str(r), *(cell(data.ratings(c, r)) for c in data.conditions)] for r in rounds],
    )
    lines += [
        "",
        "Explanation ratings: closing answers that start with a number from 1 to 7.",
        "",
    ]
    lines += _table(
        ["question", *data.conditions],
        [
            [q, *(cell(data.explanation_ratings(c, q)) for c in data.conditions)]
            for q in EXPLANATION_QUESTIONS
        ],
    )
    return [*lines, ""]


def _interview(data: ReportData) -> list[str]:
    lines = ["## Interview answers", ""]
    if not data.interview:
        return [*lines, "No answers yet.", ""]
    wording = dict(INTERVIEW_QUESTIONS)
    for key, _ in INTERVIEW_QUESTIONS:
        answers = [row for row in data.interview if row["question"] == key]
        if not answers:
            continue
        lines += [f"### {escape_markdown(wording[key])}", ""]
        body = [
            f"{safe_line(str(row['session_id']))} ({safe_line(str(row['condition']))}): "
            f"{safe_line(str(row['answer']))}"
            for row in answers
        ]
        lines += [fenced(body), ""]
    return lines


def write_report(study: Study, out: Path) -> ReportFiles:
    """Write the report of `study` into the folder `out` (made if need be; files replaced).

    `StudyError` if `out` cannot be written. The export's tables go into `out/tables`.
    """
    from engine.session.export import study_tables, write_tables

    out = Path(out).expanduser()
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise StudyError(f"cannot be made ({error.strerror or error})", path=out) from error
    # Two passes over the files: the export's (read and validated: its tables, and which
    # files it skipped) and the stored policies'. Measured here, a forked second process for
    # one of them was slower than both in turn on two busy cores, so they run in turn.
    tables = study_tables(study.sessions_dir)
    data = report_data(study, tables, stored_policies(study))
    # The export refuses to replace an earlier export unless told (where it can be told):
    # a report is written again on every run.
    options = {"force": True} if "force" in inspect.signature(write_tables).parameters else {}
    try:
        figures = write_figures(data, out)
        table_files = write_tables(tables, out / "tables", **options)
        numbers = out / "report.json"
        numbers.write_text(json.dumps(data.to_json(), indent=1) + "\n", encoding="utf-8")
        report = out / "report.md"
        names = [str(path.relative_to(out)) for path in table_files]
        report.write_text(report_markdown(data, figures, names), encoding="utf-8")
    except OSError as error:
        raise StudyError(f"cannot be written ({error.strerror or error})", path=out) from error
    return ReportFiles(report, numbers, tuple(figures.values()), tuple(table_files), data)
