"""The comparison's figure (``drake-adaptive compare``), from the table of
:func:`drake_adaptive.benchmarks.compare.comparison_table`.

Four panels, per suite and planner: success over the success denominator
(BARN's own 1 m success marked on each bar), path over the grid's shortest
way, mean time to arrive (log scale: the planners differ tenfold), and
BARN's score at the robot's own v_max and at the challenge's 2 m/s. Titles
and the legend name only what the table holds: a collision note only when
some run collided, the crossings' reference only when crossings ran."""

import os
import typing

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from drake_adaptive.benchmarks.compare import SUITES
# figures' plt: it picks the backend (Agg without a display) first.
from drake_adaptive.viz.figures import plt


def plot_comparison(table: typing.Sequence[dict]):
    """The comparison figure of ``table`` (see the module docstring)."""
    suites = [s for s in SUITES if any(t["suite"] == s for t in table)]
    planners = sorted({t["planner"] for t in table},
                      key=lambda p: (p != "paper", p))
    by = {(t["suite"], t["planner"]): t for t in table}
    figure, axes = plt.subplots(2, 2, figsize=(13, 8.6))
    (ax, bx), (cx, dx) = axes
    width = 0.8 / max(1, len(planners))
    x = np.arange(len(suites))
    cmap = plt.get_cmap("tab10")
    collided = False
    times = []
    for k, planner in enumerate(planners):
        offsets = x - 0.4 + width * (k + 0.5)
        for o, suite in zip(offsets, suites):
            entry = by.get((suite, planner))
            if not entry:
                continue
            color = cmap(k % 10)
            success = entry.get("success")
            barn = entry.get("barn_success")
            if success is not None:
                ax.bar(o, 100 * success, width, color=color)
                # Above BARN's tick too where it stands over the bar,
                # which would strike the number through.
                top = max(success, barn if barn is not None else 0.0)
                ax.text(o, 100 * top + 1.5, f"{100 * success:.0f}",
                        ha="center", fontsize=7)
            if barn is not None:
                ax.plot(o, 100 * barn, "_", color="black", ms=9, mew=1.5,
                        zorder=3, clip_on=False)
            if entry.get("collision"):
                collided = True
                # Staggered: the labels of neighbouring bars overlap at
                # three digits.
                ax.text(o, 105 + 5 * (k % 2), f"{entry['collision']}c",
                        ha="center", fontsize=7, color="red")
            ratio = entry.get("mean_shortest_ratio")
            if ratio is None and suite == "crossing":
                ratio = entry.get("mean_path_ratio")
            if ratio is not None:
                bx.bar(o, ratio, width, color=color)
            arrive = entry.get("mean_time_to_arrive")
            if arrive is not None:
                cx.bar(o, arrive, width, color=color)
                # Upright: three-digit times of neighbouring bars
                # overlap when written across.
                cx.text(o, arrive * 1.08, f"{arrive:.0f}", ha="center",
                        va="bottom", rotation=90, fontsize=7)
                times.append(arrive)
            score = entry.get("mean_barn_score")
            if score is not None:
                dx.bar(o, score, width, color=color)
            fast = entry.get("mean_barn_score_2ms")
            if fast is not None:
                dx.plot(o, fast, "D", color="black", ms=4, zorder=3,
                        clip_on=False)
    for axis, label in (
            (ax, "success (%)"),
            (bx, "mean path / shortest way for the body"),
            (cx, "mean time to arrive (s)"),
            (dx, "mean BARN score")):
        axis.set_xticks(x, suites)
        axis.set_ylabel(label)
    ax.set_ylim(0, 116)
    ax.set_yticks([0, 20, 40, 60, 80, 100])
    ax.set_title("success over worlds not proved unreachable"
                 + ("; red 'Nc': N runs collided" if collided else ""),
                 fontsize=10)
    bx.axhline(1.0, color="gray", lw=0.8, ls=":")
    bx.set_title("path ratio, runs that reached" + (
        " (crossings: over the straight way)" if "crossing" in suites
        else ""), fontsize=10)
    if times:
        cx.set_yscale("log")
        cx.set_ylim(min(times) / 2.0, max(times) * 2.0)
    cx.set_title("time to arrive, runs that reached (log scale)",
                 fontsize=10)
    dx.set_ylim(0, 0.55)
    dx.set_title("BARN score 1_success T_opt / clip(T, 2 T_opt, 8 T_opt)",
                 fontsize=10)
    handles = [Patch(color=cmap(k % 10)) for k in range(len(planners))]
    labels = list(planners)
    if any(t.get("barn_success") is not None for t in table):
        handles.append(Line2D([], [], marker="_", color="black", ls="",
                              ms=9, mew=1.5))
        labels.append("BARN success (within 1 m, no collision)")
    if any(t.get("mean_barn_score_2ms") is not None for t in table):
        handles.append(Line2D([], [], marker="D", color="black", ls="",
                              ms=4))
        labels.append("BARN score, T_opt at 2 m/s (bars: at v_max)")
    figure.legend(handles, labels, loc="lower center",
                  ncol=min(4, len(labels)), fontsize=8)
    figure.tight_layout(rect=(0, 0.06, 1, 1))
    return figure


def write_comparison_figure(table: typing.Sequence[dict], out: str) -> str:
    """Writes ``out``/comparison.png; returns its path."""
    from drake_adaptive.viz.outputs import save_figure
    path = os.path.join(out, "comparison.png")
    figure = plot_comparison(table)
    save_figure(figure, path, force=True, dpi=120)
    plt.close(figure)
    return path
