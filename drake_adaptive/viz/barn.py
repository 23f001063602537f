"""The BARN benchmark's summary figure (``drake-adaptive barn --out``)."""

import math
import typing

import numpy as np
from matplotlib.ticker import MaxNLocator

from drake_adaptive.benchmarks.summary import BenchmarkRun, summarize
# figures' plt: it picks the backend (Agg without a display) first.
from drake_adaptive.viz.figures import draw_obstacles, plt
from drake_adaptive.worlds.barn import GOAL, START, load_barn_scenario


def plot_barn(runs: typing.Sequence[BenchmarkRun], folder: str, *,
              title: str = ""):
    """The summary figure: per world, the path ratio of each run that
    reached and the outcome of each that did not (left); the driven paths
    of up to six runs that did not reach, over their worlds (right)."""
    colors = {"reached": "tab:green", "stuck": "tab:orange",
              "timeout": "tab:purple", "collision": "tab:red",
              "missed": "tab:brown", "fault": "black", "error": "black"}
    failures = [r for r in runs if r.outcome != "reached" and r.path][:6]
    columns = len(failures)
    figure = plt.figure(figsize=(6.0 + 2.0 * columns, 5.5))
    grid = figure.add_gridspec(1, 1 + columns,
                               width_ratios=[3.0] + [1.0] * columns)
    ax = figure.add_subplot(grid[0, 0])
    summary = summarize(runs)
    indices = [int(r.world.split("_")[1]) for r in runs]
    top = max([r.path_ratio for r in runs if r.outcome == "reached"
               and math.isfinite(r.path_ratio)] + [1.5]) + 0.3
    for k, run in zip(indices, runs):
        if run.outcome == "reached":
            ax.plot(k, run.path_ratio, "o", color=colors["reached"], ms=4)
        else:
            ax.plot(k, top, "v", color=colors.get(run.outcome, "black"),
                    ms=6)
        if run.reachable is False:
            ax.plot(k, top + 0.12, "x", color="gray", ms=5)
    for outcome, color in colors.items():
        count = summary.get(outcome, summary["reached"] if outcome ==
                            "reached" else 0)
        if count:
            ax.plot([], [], "o" if outcome == "reached" else "v",
                    color=color, label=f"{outcome} ({count})")
    ax.axhline(1.0, color="gray", lw=0.8, ls=":")
    ax.axhline(top - 0.15, color="gray", lw=0.5)
    ax.text(0.01, top + 0.04, "not reached (x: unreachable)",
            transform=ax.get_yaxis_transform(), fontsize=8, color="gray")
    ax.set_xlabel("BARN world")
    # World indices are whole numbers: no tick at world 0.5.
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_ylabel("path length / reference length (reached)")
    low = min([r.path_ratio for r in runs if r.outcome == "reached"
               and math.isfinite(r.path_ratio)] + [1.0])
    ax.set_ylim(min(0.8, low - 0.05), top + 0.3)
    success = summary["success"]
    ax.set_title(title or (
        f"{runs[0].planner if runs else ''}: "
        f"{summary['reached']}/{summary['reachable']} reachable worlds "
        f"reached ({'-' if success is None else f'{success:.0%}'})"))
    ax.legend(loc="upper right", fontsize=8)
    for column, run in enumerate(failures):
        axw = figure.add_subplot(grid[0, 1 + column])
        index = int(run.world.split("_")[1])
        scenario = load_barn_scenario(folder, index)
        draw_obstacles(axw, scenario.obstacles)
        path = np.asarray(run.path)
        axw.plot(path[:, 0], path[:, 1], color=colors.get(
            run.outcome, "black"), lw=1.2)
        axw.plot(*START[:2], "ks", ms=4)
        axw.plot(*GOAL, "k*", ms=8)
        axw.set_aspect("equal")
        axw.set_xlim(-5.0, 0.5)
        axw.set_ylim(-0.5, 13.5)
        axw.set_xticks([])
        axw.set_yticks([])
        axw.set_title(f"{run.world}\n{run.outcome}", fontsize=9)
    figure.tight_layout()
    return figure
