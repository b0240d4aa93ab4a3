"""`study power --plot FILE`: power against participants, one line per comparison and round.

matplotlib is imported here only (Agg: no display is needed, over SSH too).
"""

from __future__ import annotations

from pathlib import Path

from engine.study.power import PowerResult


def write_power_plot(result: PowerResult, path: Path) -> Path:
    """Draw each (pair, round)'s power with its Wilson interval against the study's size."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, ax = plt.subplots(figsize=(6.4, 4.0), dpi=120)
    lines = sorted({(r.first, r.second, r.round) for r in result.rows})
    for first, second, round_index in lines:
        rows = [
            r for r in result.rows if (r.first, r.second, r.round) == (first, second, round_index)
        ]
        xs = [r.participants for r in rows]
        ys = [r.power for r in rows]
        errors = [[r.power - r.low for r in rows], [r.high - r.power for r in rows]]
        label = f"{first} − {second}, round {round_index}"
        ax.errorbar(xs, ys, yerr=errors, marker="o", capsize=3, label=label)
    ax.axhline(0.8, color="grey", linestyle=":", linewidth=1)
    ax.set_ylim(-0.02, 1.02)
    ax.set_xlabel("participants in the study")
    ax.set_ylabel("power (share of studies finding it)")
    ax.set_title(f"{result.studies} simulated studies, {result.people} people, seed {result.seed}")
    ax.legend(loc="lower right", fontsize="small")
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, format="png")
    plt.close(figure)
    return path
