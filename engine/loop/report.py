"""The experiment's results as a text table shaped like the paper's Table 1, and as PNG plots.

Kept beside the experiment (not in the CLI) so that notebooks print and plot the same way;
matplotlib is imported only inside `write_violin_plots`, with the Agg backend (no display).
"""

from __future__ import annotations

import statistics
import textwrap
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from engine.features import FEATURE_NAMES
from engine.loop.intervals import bootstrap_interval, paired_difference
from engine.session.models import Session


def _cell(values: Sequence[float], digits: int, *, interval: bool = True) -> str:
    """'0.52' or, over several seeds, '0.52 [0.41, 0.63]' (mean and 95% bootstrap interval)."""
    if not values:
        return "-"
    if len(values) == 1 or not interval:
        return f"{statistics.fmean(values):.{digits}f}"
    found = bootstrap_interval(values)
    return f"{found.mean:.{digits}f} [{found.low:.{digits}f}, {found.high:.{digits}f}]"


def _slip_label(slip: float) -> str:
    return f"slip {slip:g}"


def grouped(rows: Iterable[Mapping[str, Any]], key: str) -> dict[tuple[float, int], list[float]]:
    """`key`'s values per (slip, round), over seeds."""
    out: dict[tuple[float, int], list[float]] = {}
    for row in rows:
        out.setdefault((float(row["slip"]), int(row["round"])), []).append(float(row[key]))
    return out


def format_table(rows: Sequence[Mapping[str, Any]], *, title: str = "") -> str:
    """Rounds as rows, one column per slip level: win rate and mean return (Table 1's shape).

    With several seeds each cell shows the mean win rate with its 95% bootstrap interval
    over the seeds, and the mean return.
    """
    if not rows:
        return "(no rows)"
    slips = sorted({float(r["slip"]) for r in rows})
    rounds = sorted({int(r["round"]) for r in rows})
    seeds = sorted({int(r["seed"]) for r in rows})
    wins, returns = grouped(rows, "win_rate"), grouped(rows, "mean_return")
    header = ["round", *(_slip_label(s) for s in slips)]
    body = [
        [
            str(rnd),
            *(
                f"{_cell(wins.get((s, rnd), []), 2)} "
                f"({_cell(returns.get((s, rnd), []), 0 if len(seeds) > 1 else 1, interval=False)})"
                for s in slips
            ),
        ]
        for rnd in rounds
    ]
    widths = [max(len(line[i]) for line in [header, *body]) for i in range(len(header))]

    def line(cells: Sequence[str]) -> str:
        return "  ".join(c.ljust(w) for c, w in zip(cells, widths, strict=True)).rstrip()

    seeds_text = ", ".join(str(s) for s in seeds)
    lines = textwrap.wrap(title, 80) if title else []
    lines += [
        f"Win rate (mean return) by round; seed{'s' if len(seeds) > 1 else ''} {seeds_text}"
        + (", mean [95% interval] over seeds" if len(seeds) > 1 else ""),
        line(header),
        line(["-" * w for w in widths]),
        *(line(b) for b in body),
    ]
    return "\n".join(lines).rstrip()


def format_comparison(rows: Sequence[Mapping[str, Any]], first: str, second: str) -> str:
    """The paired difference of win rates `first − second` per slip level and round, with
    its 95% bootstrap interval over the seeds both conditions ran."""
    found = paired_difference(rows, first, second)
    if not found:
        return f"(no seeds ran both {first} and {second})"
    slips = sorted({slip for slip, _ in found})
    rounds = sorted({rnd for _, rnd in found})
    lines = [f"Win rate {first} − {second}, paired by seed: mean [95% interval]"]
    header = ["round", *(_slip_label(s) for s in slips)]
    body = [
        [str(rnd), *(str(found[(s, rnd)]) if (s, rnd) in found else "-" for s in slips)]
        for rnd in rounds
    ]
    widths = [max(len(line[i]) for line in [header, *body]) for i in range(len(header))]
    for cells in [header, ["-" * w for w in widths], *body]:
        lines.append("  ".join(c.ljust(w) for c, w in zip(cells, widths, strict=True)).rstrip())
    last = rounds[-1]
    average = statistics.fmean(found[(s, last)].mean for s in slips if (s, last) in found)
    lines.append(f"Round {last}, averaged over the slip levels: {average:+.2f}")
    return "\n".join(lines)


def shap_rows_by_round(sessions: Iterable[Session], slip: float) -> dict[int, list[list[float]]]:
    """Per round, the per-row Shapley values of every session at `slip`, each row repeated by
    its visit count (so a plot weighs states the way the summary does)."""
    out: dict[int, list[list[float]]] = {}
    for session in sessions:
        if session.world.slip != slip:
            continue
        for record in session.rounds:
            values = record.shap_values
            if values is None:
                continue
            weights = values.weights or [1.0] * len(values.values)
            bucket = out.setdefault(record.index, [])
            for row, weight in zip(values.values, weights, strict=True):
                bucket.extend([row] * max(1, round(weight)))
    return out


def write_violin_plots(sessions: Sequence[Session], folder: Path) -> list[Path]:
    """One PNG per slip level: violins of each feature's Shapley values across rounds.

    Like the paper's appendix figures; returns the files written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for slip in sorted({s.world.slip for s in sessions}):
        by_round = shap_rows_by_round(sessions, slip)
        if not by_round:
            continue
        rounds = sorted(by_round)
        fig, axes = plt.subplots(
            1, len(FEATURE_NAMES), figsize=(3.2 * len(FEATURE_NAMES), 3.6), sharey=True
        )
        for j, (ax, name) in enumerate(zip(axes, FEATURE_NAMES, strict=True)):
            data = [[row[j] for row in by_round[r]] for r in rounds]
            ax.violinplot(data, positions=rounds, showmeans=True, showextrema=True)
            ax.axhline(0.0, color="grey", linewidth=0.6)
            ax.set_title(name, fontsize=9)
            ax.set_xticks(rounds)
            ax.set_xlabel("round")
        axes[0].set_ylabel("Shapley value")
        fig.suptitle(f"Shapley values of the learned reward per feature, slip {slip:g}")
        fig.tight_layout()
        path = folder / f"shap_violins_slip_{slip:g}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)
    return written
