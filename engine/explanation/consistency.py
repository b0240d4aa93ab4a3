"""The explainer consistency test: ask N times for the same round, measure the agreement.

The paper judged consistency by eye; here it is objective (DESIGN §8): how often the runs
recommend changing the same features, and how often they want the same change for each.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from itertools import combinations
from typing import Any

from engine.explanation.base import Explainer, ShouldStop, raise_if_stopped
from engine.explanation.context import ExplanationContext
from engine.explanation.types import Explanation

DEFAULT_RUNS = 10


@dataclass(frozen=True)
class ChangeAgreement:
    """How the runs agree on the change wanted for one feature.

    `recommended_share` is the share of all runs that recommend a change for the feature;
    `agreement` is the share of those runs that ask for the modal change (0 if none does).
    """

    feature: str
    recommended_share: float
    modal_change: str | None
    agreement: float

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-ready values."""
        return {
            "feature": self.feature,
            "recommended_share": self.recommended_share,
            "modal_change": self.modal_change,
            "agreement": self.agreement,
        }


@dataclass(frozen=True)
class ConsistencyResult:
    """Agreement among `runs` explanations of one round.

    `mean_pairwise_jaccard`: mean Jaccard similarity of the sets of features recommended for
    change, over all pairs of runs (two empty sets agree fully); `modal_set_share`: share of
    runs whose set equals the most common one; `changes`: per feature, see `ChangeAgreement`;
    `fallbacks`: runs answered by the offline fallback (they inflate agreement);
    `contradiction_runs`: runs with at least one `contradiction` check; `no_change_share`:
    share of runs that recommend no change at all ("no change needed" is an answer too: the
    one every run should give for an agent at its best, and it counts in the agreement).
    """

    runs: int
    backend: str
    model: str
    mean_pairwise_jaccard: float
    modal_set: tuple[str, ...]
    modal_set_share: float
    changes: tuple[ChangeAgreement, ...]
    fallbacks: int
    contradiction_runs: int
    no_change_share: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-ready values (for `wumpus-tui consistency --json` and session files)."""
        return {
            "runs": self.runs,
            "backend": self.backend,
            "model": self.model,
            "mean_pairwise_jaccard": self.mean_pairwise_jaccard,
            "modal_set": list(self.modal_set),
            "modal_set_share": self.modal_set_share,
            "changes": [change.to_dict() for change in self.changes],
            "fallbacks": self.fallbacks,
            "contradiction_runs": self.contradiction_runs,
            "no_change_share": self.no_change_share,
        }


def jaccard(a: frozenset[str], b: frozenset[str]) -> float:
    """|a ∩ b| / |a ∪ b|, and 1 for two empty sets (both say: change nothing)."""
    union = a | b
    return 1.0 if not union else len(a & b) / len(union)


def _modal(counter: Counter) -> tuple[Any, int]:
    """The most common item and its count; ties go to the smallest item (deterministic)."""
    best = max(counter.values())
    return min((k for k, v in counter.items() if v == best), key=repr), best


def consistency_of(
    explanations: Sequence[Explanation], feature_names: Sequence[str]
) -> ConsistencyResult:
    """The agreement numbers of `explanations` (of one round), per `feature_names`."""
    if not explanations:
        raise ValueError("consistency needs at least one explanation")
    runs = len(explanations)
    sets = [frozenset(rec.feature for rec in e.recommendations) for e in explanations]
    pairs = list(combinations(sets, 2))
    mean_jaccard = sum(jaccard(a, b) for a, b in pairs) / len(pairs) if pairs else 1.0
    modal_set, modal_count = _modal(Counter(tuple(sorted(s)) for s in sets))
    changes = []
    for name in feature_names:
        wanted = Counter(
            rec.change for e in explanations for rec in e.recommendations if rec.feature == name
        )
        recommending = sum(wanted.values())
        if recommending:
            change, count = _modal(wanted)
            changes.append(ChangeAgreement(name, recommending / runs, change, count / recommending))
        else:
            changes.append(ChangeAgreement(name, 0.0, None, 0.0))
    first = explanations[0]
    return ConsistencyResult(
        runs=runs,
        backend=first.backend if first.fallback_from is None else first.fallback_from,
        model=first.model,
        mean_pairwise_jaccard=mean_jaccard,
        modal_set=modal_set,
        modal_set_share=modal_count / runs,
        changes=tuple(changes),
        fallbacks=sum(e.fallback_from is not None for e in explanations),
        contradiction_runs=sum(
            any(c.kind == "contradiction" for c in e.checks) for e in explanations
        ),
        no_change_share=sum(not s for s in sets) / runs,
    )


def measure_consistency(
    explainer: Explainer,
    context: ExplanationContext,
    *,
    runs: int = DEFAULT_RUNS,
    progress: Callable[[int, int], None] | None = None,
    should_stop: ShouldStop | None = None,
) -> ConsistencyResult:
    """Ask `explainer` `runs` times to explain `context`, and measure the agreement.

    `progress(done, runs)` is called after each run; `should_stop` cancels between runs.
    """
    if runs < 1:
        raise ValueError(f"runs must be at least 1, got {runs}")
    explanations = []
    for done in range(1, runs + 1):
        raise_if_stopped(should_stop)
        explanations.append(explainer.explain(context, should_stop=should_stop))
        if progress is not None:
            progress(done, runs)
    result = consistency_of(explanations, [item.name for item in context.summary])
    # Named after the explainer asked, even when every run fell back to the offline text.
    return replace(result, backend=explainer.backend, model=explainer.model)
