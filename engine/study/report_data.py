"""The study report's numbers (DESIGN §15), computed from the session files as they are now.

Per condition and round: the agent's exact win rate (the stored policy evaluated exactly,
so sampling noise does not blur a comparison of a dozen people), its mean with a 95%
percentile bootstrap interval over participants (`engine.loop.intervals`); the difference
between two conditions with the bootstrap interval of a difference of means (participants
of two arms are different people: the groups are resampled apart); the games each
participant gave before the agent first won at least `NEEDED_SHARE` of the optimum; the
perceived-success ratings (each round's 1-7) and the explanation ratings (the closing
answers on understanding, help and trust that start with a number from 1 to 7); and who is
left out, and why. Works on a study in progress: a round counts once it has a policy.
"""

from __future__ import annotations

import itertools
import json
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from engine.file_limits import MAX_SESSION_FILE_BYTES, read_limited
from engine.loop.intervals import RESAMPLES, Interval, bootstrap_interval
from engine.text_safety import safe_line

if TYPE_CHECKING:
    from engine.session.export import StudyTables
    from engine.study.study import Study

NEEDED_SHARE = 0.9
"""A participant "needed" the games they gave until the agent first won this share of the
optimum's exact win rate (the experiment's measure, DESIGN §13)."""

EXPLANATION_QUESTIONS = ("understood", "helpful", "trust")
"""The closing questions read as explanation ratings when an answer starts with 1-7."""

_LEADING_RATING = re.compile(r"^\s*([1-7])(?![0-9.,])")


def leading_rating(answer: str) -> int | None:
    """The 1-7 rating an answer starts with ('5 - clear' → 5; '10', '5.5', 'five' → None)."""
    found = _LEADING_RATING.match(answer)
    return int(found.group(1)) if found else None


def difference_interval(
    first: Sequence[float], second: Sequence[float], *, seed: int = 0, level: float = 0.95
) -> Interval:
    """mean(first) − mean(second) with its percentile bootstrap interval, each group
    resampled on its own (`n` is the smaller group's size). Needs a value in each."""
    a = np.asarray(first, dtype=np.float64)
    b = np.asarray(second, dtype=np.float64)
    if len(a) == 0 or len(b) == 0:
        raise ValueError("give at least one value in each group")
    mean = float(a.mean() - b.mean())
    rng = np.random.default_rng(seed)
    means_a = a[rng.integers(0, len(a), size=(RESAMPLES, len(a)))].mean(axis=1)
    means_b = b[rng.integers(0, len(b), size=(RESAMPLES, len(b)))].mean(axis=1)
    tail = (1 - level) / 2
    low, high = np.quantile(means_a - means_b, [tail, 1 - tail])
    return Interval(mean, float(low), float(high), min(len(a), len(b)), level)


@dataclass(frozen=True)
class ParticipantResult:
    """One participant's numbers: exact win rate per round, games given per round (all
    games up to and including it), ratings per round, and the games they needed."""

    id: str
    condition: str
    assigned: str
    win_rates: dict[int, float]
    games_by_round: dict[int, int]
    ratings: dict[int, int]
    games_needed: int | None
    explanation_ratings: dict[str, int]


@dataclass(frozen=True)
class LeftOut:
    """A participant (or a file) the numbers leave out, and why."""

    id: str
    reason: str


@dataclass
class ReportData:
    """Everything the report shows, as numbers (also written as `report.json`)."""

    title: str
    conditions: tuple[str, ...]
    optimum: float
    participants: list[ParticipantResult] = field(default_factory=list)
    left_out: list[LeftOut] = field(default_factory=list)
    interview: list[dict[str, Any]] = field(default_factory=list)

    @property
    def rounds(self) -> list[int]:
        """Every round some participant has a trained policy for."""
        return sorted({r for p in self.participants for r in p.win_rates})

    def win_rates(self, condition: str, round_index: int) -> list[float]:
        """The exact win rates of `condition`'s participants at `round_index`."""
        return [
            p.win_rates[round_index]
            for p in self.participants
            if p.condition == condition and round_index in p.win_rates
        ]

    def win_rate(self, condition: str, round_index: int) -> Interval | None:
        """Mean win rate with its interval over participants (None: nobody yet)."""
        values = self.win_rates(condition, round_index)
        return bootstrap_interval(values) if values else None

    def pairs(self) -> list[tuple[str, str]]:
        """The condition pairs compared: explained − none first, then the others."""
        pairs = list(itertools.combinations(self.conditions, 2))
        wanted = ("explained", "none")
        if wanted in pairs:
            pairs.remove(wanted)
            pairs.insert(0, wanted)
        elif ("none", "explained") in pairs:
            pairs.remove(("none", "explained"))
            pairs.insert(0, wanted)
        return pairs

    def difference(self, first: str, second: str, round_index: int) -> Interval | None:
        """Win rate `first − second` at a round with its interval (None: a side is empty)."""
        a, b = self.win_rates(first, round_index), self.win_rates(second, round_index)
        return difference_interval(a, b) if a and b else None

    def games_needed(self, condition: str) -> tuple[list[int], int]:
        """The games `condition`'s participants needed, and how many have not got there."""
        mine = [p for p in self.participants if p.condition == condition]
        reached = [p.games_needed for p in mine if p.games_needed is not None]
        return reached, len(mine) - len(reached)  # type: ignore[return-value]

    def ratings(self, condition: str, round_index: int) -> list[int]:
        """The perceived-success ratings `condition` gave round `round_index`."""
        return [
            p.ratings[round_index]
            for p in self.participants
            if p.condition == condition and round_index in p.ratings
        ]

    def explanation_ratings(self, condition: str, question: str) -> list[int]:
        """The 1-7 answers of `condition`'s participants to one explanation question."""
        return [
            p.explanation_ratings[question]
            for p in self.participants
            if p.condition == condition and question in p.explanation_ratings
        ]

    def to_json(self) -> dict[str, Any]:
        """The numbers as plain JSON (`report.json`): what the markdown's tables show."""

        def interval(found: Interval | None) -> dict[str, float] | None:
            if found is None:
                return None
            return {"mean": found.mean, "low": found.low, "high": found.high, "n": found.n}

        rounds = self.rounds
        return {
            "title": self.title,
            "conditions": list(self.conditions),
            "optimum": self.optimum,
            "win_rate": {
                c: {str(r): interval(self.win_rate(c, r)) for r in rounds} for c in self.conditions
            },
            "difference": {
                f"{a} - {b}": {str(r): interval(self.difference(a, b, r)) for r in rounds}
                for a, b in self.pairs()
            },
            "participants": [
                {
                    "id": p.id,
                    "condition": p.condition,
                    "assigned": p.assigned,
                    "win_rates": {str(r): w for r, w in sorted(p.win_rates.items())},
                    "games_needed": p.games_needed,
                    "ratings": {str(r): v for r, v in sorted(p.ratings.items())},
                    "explanation_ratings": p.explanation_ratings,
                }
                for p in self.participants
            ],
            "left_out": [{"id": item.id, "reason": item.reason} for item in self.left_out],
        }


StoredPolicies = dict[str, "tuple[dict[str, Any], list[tuple[int, list[list[int]]]]] | str"]
"""Per participant id: the world settings and each round's (index, policy), or why not."""


def _policies(path: Any) -> tuple[dict[str, Any], list[tuple[int, list[list[int]]]]]:
    """The world settings and each round's (index, policy) of a session file that the
    export's pass reads and validates too (its verdict decides; plain JSON is enough here)."""
    raw = json.loads(read_limited(path, MAX_SESSION_FILE_BYTES).decode("utf-8"))
    rounds = [
        (int(record["index"]), record["policy"])
        for record in raw.get("rounds", [])
        if record.get("policy") is not None
    ]
    return raw["world"], rounds


def stored_policies(study: Study) -> StoredPolicies:
    """Every participant's stored policies (participants without a file are absent)."""
    out: StoredPolicies = {}
    for participant in study.participants():
        path = study.sessions_dir / f"{participant.id}.json"
        if participant.consent == "declined" or not path.exists():
            continue
        try:
            out[participant.id] = _policies(path)
        except (OSError, ValueError, KeyError, TypeError, AttributeError) as error:
            out[participant.id] = safe_line(str(error)) or type(error).__name__
    return out


def report_data(
    study: Study, tables: StudyTables, policies: StoredPolicies | None = None
) -> ReportData:
    """The report's numbers for `study`, from the export's `tables` of its sessions folder
    (their rows and the files they skipped) and each readable session's stored policies
    (`stored_policies`, read now if not given)."""
    from engine.session.models import WorldSettings
    from engine.study.exact_rates import exact_win_rates, optimal_win_rate

    if policies is None:
        policies = stored_policies(study)
    settings = study.settings
    config = settings.world.to_config()
    data = ReportData(settings.title, settings.conditions, optimal_win_rate(config))
    skipped = {path.name: reason for path, reason in tables.skipped}
    rows: dict[str, list[dict[str, Any]]] = {}
    for row in tables.rounds:
        rows.setdefault(str(row["session_id"]), []).append(row)
    games: dict[str, list[dict[str, Any]]] = {}
    for row in tables.demonstrations:
        games.setdefault(str(row["session_id"]), []).append(row)
    answers: dict[str, dict[str, str]] = {}
    for row in tables.interview:
        answers.setdefault(str(row["session_id"]), {})[str(row["question"])] = str(row["answer"])
    data.interview = list(tables.interview)
    known = set()
    for participant in study.participants():
        name = f"{participant.id}.json"
        known.add(name)
        stored = policies.get(participant.id)
        if participant.consent == "declined":
            data.left_out.append(LeftOut(participant.id, "declined the consent"))
            continue
        if name in skipped:
            reason = safe_line(skipped[name])
            data.left_out.append(LeftOut(participant.id, f"unreadable session file: {reason}"))
            continue
        if stored is None:
            data.left_out.append(LeftOut(participant.id, "has not started"))
            continue
        try:
            if isinstance(stored, str):
                raise ValueError(stored)
            world, found = stored
            world_config = WorldSettings.model_validate(world).to_config()
        except ValueError as error:
            data.left_out.append(
                LeftOut(participant.id, f"unreadable session file: {safe_line(str(error))}")
            )
            continue
        if not found:
            data.left_out.append(LeftOut(participant.id, "no round trained yet"))
            continue
        rates = exact_win_rates(world_config, [np.asarray(p) for _, p in found])
        win_rates = {index: rate for (index, _), rate in zip(found, rates, strict=True)}
        data.participants.append(
            _participant(participant, win_rates, rows, games, answers, data.optimum)
        )
    for name, reason in sorted(skipped.items()):
        if name not in known:
            data.left_out.append(
                LeftOut(name, f"a file that belongs to no participant: {safe_line(reason)}")
            )
    return data


def _participant(
    participant: Any,
    win_rates: dict[int, float],
    rounds: dict[str, list[dict[str, Any]]],
    games: dict[str, list[dict[str, Any]]],
    answers: dict[str, dict[str, str]],
    optimum: float,
) -> ParticipantResult:
    """One participant's numbers from their rows and exact win rates."""
    pid = participant.id
    given = [int(row["round"]) for row in games.get(pid, [])]
    games_by_round = {r: sum(1 for g in given if g <= r) for r in win_rates}
    ratings = {
        int(row["round"]): int(row["rating"])
        for row in rounds.get(pid, [])
        if row.get("rating") not in (None, "")
    }
    needed = next(
        (games_by_round[r] for r in sorted(win_rates) if win_rates[r] >= NEEDED_SHARE * optimum),
        None,
    )
    mine = answers.get(pid, {})
    explanation = {
        q: rating
        for q in EXPLANATION_QUESTIONS
        if (rating := leading_rating(mine.get(q, ""))) is not None
    }
    return ParticipantResult(
        pid,
        participant.condition,
        participant.assigned,
        win_rates,
        games_by_round,
        ratings,
        needed,
        explanation,
    )
