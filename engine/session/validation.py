"""Cross-field checks of a session, and pydantic errors turned into plain-words `SessionError`s.

Field types are checked by the models; what needs the whole session (ids unique, training sets
referring to real demonstrations, cells inside this map, the policy's shape) is checked here,
and every problem carries the field path so the user is told exactly where the file is wrong.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pydantic import ValidationError

from engine.evaluation_result import evaluation_work_problem
from engine.session.errors import SessionError, printable

if TYPE_CHECKING:
    from engine.session.models import Session

MAX_REPORTED = 5
"""At most this many problems are listed in one message (the rest are counted)."""


class SessionContentError(ValueError):
    """Raised inside the model validator; pydantic keeps it, `to_session_error` unpacks it."""

    def __init__(self, problems: list[tuple[str, str]]) -> None:
        super().__init__("; ".join(f"{field}: {problem}" for field, problem in problems))
        self.problems = problems


def check_session(session: Session) -> None:
    """Raise `SessionContentError` listing every cross-field problem of `session`."""
    problems: list[tuple[str, str]] = []
    # Each within its own limit, together they may ask for an evaluation of hours.
    too_much = evaluation_work_problem(session.loop.episodes, session.world.max_steps)
    if too_much is not None:
        problems.append(("loop.episodes", too_much))
    ncells = session.world.ncells
    cell_range = f"the {session.world.map_name} map has cells 0 to {ncells - 1}"

    def check_cell(field: str, cell: int) -> None:
        if not 0 <= cell < ncells:
            problems.append((field, f"cell {cell} is outside the map ({cell_range})"))

    seen: dict[str, int] = {}
    for i, demo in enumerate(session.demonstrations):
        where = f"demonstrations[{i}]"
        if demo.id in seen:
            problems.append(
                (
                    f"{where}.id",
                    f"id {demo.id!r} is used twice (also demonstrations[{seen[demo.id]}])",
                )
            )
        seen.setdefault(demo.id, i)
        if len(demo.steps) > session.world.max_steps:  # issue 12: the horizon of learning
            problems.append(
                (
                    f"{where}.steps",
                    f"has {len(demo.steps)} steps, more than the world's max_steps "
                    f"({session.world.max_steps})",
                )
            )
        for j, step in enumerate(demo.steps):
            check_cell(f"{where}.steps[{j}].agent", step.agent)
            check_cell(f"{where}.steps[{j}].monster", step.monster)
        check_cell(f"{where}.final_agent", demo.final_agent)
        check_cell(f"{where}.final_monster", demo.final_monster)

    for i, record in enumerate(session.rounds):
        where = f"rounds[{i}]"
        if record.index != i:
            problems.append(
                (
                    f"{where}.index",
                    f"is {record.index}, but rounds are numbered 0, 1, 2, ... in order",
                )
            )
        for key in ("training_set", "sampled_ids"):
            for j, demo_id in enumerate(getattr(record, key)):
                if demo_id not in seen:
                    problems.append((f"{where}.{key}[{j}]", f"no demonstration has id {demo_id!r}"))
        training = set(record.training_set)
        for demo_id, weight in record.training_weights.items():
            if demo_id not in training:
                problems.append(
                    (f"{where}.training_weights", f"{demo_id!r} is not in the training set")
                )
            elif not (weight >= 0 and weight < float("inf")):
                problems.append(
                    (f"{where}.training_weights", f"{demo_id!r} weighs {weight!r}, not >= 0")
                )
        if record.policy is not None:
            _check_policy(f"{where}.policy", record.policy, ncells, problems)
        if record.shap_values is not None:
            for j, (agent, monster) in enumerate(record.shap_values.cells):
                check_cell(f"{where}.shap_values.cells[{j}]", agent)
                check_cell(f"{where}.shap_values.cells[{j}]", monster)
    if problems:
        raise SessionContentError(problems)


def demonstration_problem(session: Session) -> tuple[str, str] | None:
    """The first demonstration its own world could not have played, as (field, problem), or
    None: a start off the map's start, a move the map does not allow, a monster off its
    track, a reward or return the world does not give, games of another map.

    Why: such a file loaded as "ready" and failed only when a round started, with the
    learner's message and no file named. The world's own rule
    (`engine.demonstration_checks`), run when a file is read (`codec.decode_session`), not on
    every change: the app's games come from the world itself.
    """
    from engine.demonstration_checks import validate_demonstration
    from engine.errors import DemonstrationError

    if not session.demonstrations:
        return None
    config = session.world.to_config()
    for i, demo in enumerate(session.demonstrations):
        try:
            validate_demonstration(config, demo)
        except DemonstrationError as error:
            return f"demonstrations[{i}]", str(error)
    return None


def _check_policy(
    field: str, policy: list[list[int]], ncells: int, problems: list[tuple[str, str]]
) -> None:
    """Append problems if `policy` is not an ncells x ncells table of actions 0-3."""
    if len(policy) != ncells:
        problems.append((field, f"has {len(policy)} rows, expected {ncells} (one per agent cell)"))
        return
    if all(len(row) == ncells and min(row) >= 0 and max(row) <= 3 for row in policy):
        return  # the common case at C speed (issue 12: listing 10,000 files)
    for row_index, row in enumerate(policy):
        if len(row) != ncells:
            problems.append(
                (
                    f"{field}[{row_index}]",
                    f"has {len(row)} entries, expected {ncells} (one per monster cell)",
                )
            )
            return
        for col, action in enumerate(row):
            if not 0 <= action <= 3:
                problems.append(
                    (
                        f"{field}[{row_index}][{col}]",
                        f"action {action} is not 0-3 (left, down, right, up)",
                    )
                )
                return


_UNION_MEMBER = re.compile(r"^(int|str|float|bool|none|[a-z-]+\[.*\]|function-[a-z]+|[A-Z]\w*)$")
"""Location parts pydantic adds for union members and validators: noise to a reader."""


def field_path(loc: tuple[int | str, ...]) -> str:
    """Pydantic's error location as a readable path: ('rounds', 2, 'policy') → rounds[2].policy."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif _UNION_MEMBER.match(part):
            continue
        else:
            part = printable(part)  # issue 7: keys come from the file; "\n" or ESC in one
            out += f".{part}" if out else part
    return out


_PLAIN_WORDS = {
    "a valid tuple": "a list",
    "a valid dictionary or instance of": "an object with the fields of",
    "a valid dictionary": "an object with named fields",
    ", unable to parse string as an integer": "",
    ", unable to parse string as a number": "",
}
"""Pydantic's wording → words a non-programmer reads (JSON calls its dicts objects)."""


def _plain(error: dict[str, Any]) -> tuple[str, str]:
    """One pydantic error in plain words, and the offending value when it is short (or '')."""
    kind = error.get("type", "")
    if kind == "missing":
        return "this field is missing", ""
    if kind == "extra_forbidden":
        return "this field is not part of a session file", ""
    message = str(error.get("msg", "is not valid")).removeprefix("Value error, ")
    for jargon, plain in _PLAIN_WORDS.items():
        message = message.replace(jargon, plain)
    value = error.get("input")
    found = ""
    if isinstance(value, (int, float, str, bool)) or value is None:
        shown = repr(value)
        found = f" (found {shown})" if len(shown) <= 40 else ""
    return message[:1].lower() + message[1:], found


def to_session_error(error: ValidationError, path: Path | str | None) -> SessionError:
    """Convert pydantic's `ValidationError` into a `SessionError` naming file, field, problem.

    The alternatives of a union (e.g. `monster_start`: 'random' or a cell) are merged into one
    problem per field.
    """
    grouped: dict[str, tuple[list[str], str]] = {}
    for item in error.errors(include_url=False):
        cause = (item.get("ctx") or {}).get("error")
        prefix = field_path(tuple(item.get("loc", ())))
        if isinstance(cause, SessionContentError):
            for field, problem in cause.problems:
                grouped.setdefault(f"{prefix}.{field}" if prefix else field, ([], ""))[0].append(
                    problem
                )
            continue
        message, found = _plain(item)
        messages, _ = grouped.setdefault(prefix or "(top level)", ([], found))
        messages.append(message)
    problems = [(field, " or ".join(msgs) + found) for field, (msgs, found) in grouped.items()]
    field, problem = problems[0]
    if len(problems) > 1:
        listed = "; ".join(f"{f}: {p}" for f, p in problems[1:MAX_REPORTED])
        more = len(problems) - MAX_REPORTED
        problem += f". Also {listed}" + (f"; and {more} more problems" if more > 0 else "")
    return SessionError(problem, path=path, field=field)
