"""The BARN benchmark's summary figure (``drake-adaptive barn --out``)."""

import math
import typing

import numpy as np

from drake_adaptive.benchmarks.summary import summarize
from drake_adaptive.loop.rows import RunRow, known
# figures' plt: it picks the backend (Agg without a display) first.
from drake_adaptive.viz.figures import draw_obstacles, plt
from drake_adaptive.worlds.barn import GOAL, START, load_barn_scenario


def plot_barn(runs: typing.Sequence[RunRow], folder: str, *,
              title: str = ""):
    """The summary figure: per world, the path ratio of each run that
    reached and the outcome of each that did not (top left); per world,
    the time to arrive and BARN's time (within 1 m) against BARN's 100 s,
    with BARN's success and scores in the title (bottom left); the driven
    paths of up to six runs that did not reach, over their worlds
    (right)."""
    colors = {"reached": "tab:green", "stuck": "tab:orange",
              "timeout": "tab:purple", "collision": "tab:red",
              "missed": "tab:brown", "fault": "black", "error": "black"}
    failures = [r for r in runs if r.outcome != "reached" and r.path][:6]
    columns = len(failures)
    figure = plt.figure(figsize=(6.0 + 2.0 * columns, 8.5))
    grid = figure.add_gridspec(2, 1 + columns,
                               width_ratios=[3.0] + [1.0] * columns,
                               height_ratios=[1.6, 1.0])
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
    _world_ticks(ax, indices)
    ax.set_ylabel("path length / reference length (reached)")
    low = min([r.path_ratio for r in runs if r.outcome == "reached"
               and math.isfinite(r.path_ratio)] + [1.0])
    ax.set_ylim(min(0.8, low - 0.05), top + 0.3)
    success = summary["success"]
    ax.set_title(title or (
        f"{runs[0].planner if runs else ''}: "
        f"{summary['reached']}/{summary['reachable']} worlds (not proved "
        f"unreachable) "
        f"reached ({'-' if success is None else f'{success:.0%}'})"))
    ax.legend(loc="upper right", fontsize=8)
    _plot_times(figure.add_subplot(grid[1, 0], sharex=ax), runs, indices,
                summary)
    for column, run in enumerate(failures):
        axw = figure.add_subplot(grid[:, 1 + column])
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


MAX_TICKS = 16
"""Most world ticks on an axis: every world run, or every n-th of them."""


def _world_ticks(ax, indices) -> None:
    """Ticks at worlds that ran only (never at world 1 of a batch of the
    even ones, nor at 0.5), at most :data:`MAX_TICKS` of them."""
    worlds = sorted(set(indices))
    step = max(1, math.ceil(len(worlds) / MAX_TICKS))
    ax.set_xticks(worlds[::step])


BARN_TIME_LIMIT = 100.0
"""s: BARN's time limit, drawn for reference (the judge's criteria hold
the one that counts)."""


def _plot_times(ax, runs, indices, summary):
    """Time to arrive (reached) and BARN's time (within 1 m) per world."""
    def cell(value, fmt):
        return "-" if value is None else fmt.format(value)
    drawn = set()
    for k, run in zip(indices, runs):
        if run.outcome == "reached" and known(run.sim_time):
            ax.plot(k, run.sim_time, "o", color="tab:green", ms=4)
            drawn.add("reached")
        if known(run.barn_time):
            ax.plot(k, run.barn_time, "+", ms=7,
                    color="tab:blue" if run.barn_success else "tab:red")
            drawn.add("barn" if run.barn_success else "late")
    ax.axhline(BARN_TIME_LIMIT, color="gray", lw=0.8, ls="--")
    for key, marker, color, label in (
            ("reached", "o", "tab:green", "time to arrive (reached)"),
            ("barn", "+", "tab:blue", "BARN: first within 1 m, by 100 s"),
            ("late", "+", "tab:red", "BARN: first within 1 m, past 100 s")):
        if key in drawn:
            ax.plot([], [], marker, color=color, ms=6, ls="", label=label)
    ax.plot([], [], ls="--", color="gray", label="BARN's 100 s")
    # Room above the 100 s line for the legend, which sits over the top
    # of the axes, never over the line.
    ax.set_ylim(0.0, 1.6 * max([BARN_TIME_LIMIT] + [
        t for r in runs for t in (r.sim_time, r.barn_time)
        if known(t) and (r.outcome == "reached" or t == r.barn_time)
    ]))
    ax.set_xlabel("BARN world")
    ax.set_ylabel("time (s)")
    ax.set_title(
        f"BARN success {cell(summary.get('barn_success'), '{:.0%}')}; "
        f"BARN score {cell(summary.get('mean_barn_score'), '{:.3f}')} at "
        f"v_max, {cell(summary.get('mean_barn_score_2ms'), '{:.3f}')} at "
        f"2 m/s\nmean_dv {cell(summary.get('mean_dv'), '{:.4f}')} m/s "
        "per tick (wheel smoothness)", fontsize=9)
    ax.legend(loc="upper center", fontsize=7, ncol=2, frameon=False)
