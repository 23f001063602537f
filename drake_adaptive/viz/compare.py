"""The comparison's figure (``drake-adaptive compare``), from the table of
:func:`drake_adaptive.benchmarks.compare.comparison_table`."""

import os
import typing

import numpy as np
from matplotlib.patches import Patch

from drake_adaptive.benchmarks.compare import SUITES
# figures' plt: it picks the backend (Agg without a display) first.
from drake_adaptive.viz.figures import plt


def plot_comparison(table: typing.Sequence[dict]):
    """Success over reachable (bars, labelled; runs that collided in red
    above) per suite and planner, and the mean path over the grid's
    shortest way for the body (the one reference every suite has)."""
    suites = [s for s in SUITES if any(t["suite"] == s for t in table)]
    planners = sorted({t["planner"] for t in table},
                      key=lambda p: (p != "paper", p))
    by = {(t["suite"], t["planner"]): t for t in table}
    figure, (ax, bx) = plt.subplots(1, 2, figsize=(13, 4.8))
    width = 0.8 / max(1, len(planners))
    x = np.arange(len(suites))
    cmap = plt.get_cmap("tab10")
    for k, planner in enumerate(planners):
        offsets = x - 0.4 + width * (k + 0.5)
        for o, suite in zip(offsets, suites):
            entry = by.get((suite, planner))
            if not entry:
                continue
            success = entry.get("success")
            if success is not None:
                ax.bar(o, 100 * success, width, color=cmap(k))
                ax.text(o, 100 * success + 1, f"{100 * success:.0f}",
                        ha="center", fontsize=7)
            if entry["collision"]:
                # Staggered: the labels of neighbouring bars overlap at
                # three digits.
                ax.text(o, 105 + 5 * (k % 2), f"{entry['collision']}c",
                        ha="center", fontsize=7, color="red")
            ratio = entry.get("mean_shortest_ratio")
            if ratio is None and suite == "crossing":
                ratio = entry.get("mean_path_ratio")
            if ratio is not None:
                bx.bar(o, ratio, width, color=cmap(k))
    for axis, label in ((ax, "success over reachable worlds (%)"),
                        (bx, "mean path / shortest way for the body "
                             "(reached)")):
        axis.set_xticks(x, suites)
        axis.set_ylabel(label)
    ax.set_ylim(0, 116)
    ax.set_yticks([0, 20, 40, 60, 80, 100])
    bx.axhline(1.0, color="gray", lw=0.8, ls=":")
    ax.set_title("success; red 'Nc': N runs collided")
    bx.set_title("path ratio (crossings: over the straight 4 m)")
    figure.legend([Patch(color=cmap(k)) for k in range(len(planners))],
                  planners, loc="lower center",
                  ncol=min(8, len(planners)), fontsize=8)
    figure.tight_layout(rect=(0, 0.08, 1, 1))
    return figure


def write_comparison_figure(table: typing.Sequence[dict], out: str) -> str:
    """Writes ``out``/comparison.png; returns its path."""
    path = os.path.join(out, "comparison.png")
    figure = plot_comparison(table)
    figure.savefig(path, dpi=120)
    plt.close(figure)
    return path
