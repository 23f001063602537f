"""The comparison's figure (``drake-adaptive compare``), from the table of
:func:`drake_adaptive.benchmarks.compare.comparison_table`.

Four panels, per suite and planner: success over the success denominator
(on the BARN worlds, BARN's own 1 m success marked on each bar), path over
the grid's shortest way, mean time to arrive (log scale: the planners
differ tenfold), and, when the BARN worlds ran, BARN's score at the
robot's own v_max and at the challenge's 2 m/s on them (else the wheels'
smoothness, mean |dv| a tick, on every suite). BARN's marks are drawn on
the BARN suite only: elsewhere its 1 m and 100 s rules are not the
suite's. Titles and the legend name only what the figure holds, in words;
the suites are named as worlds ("paper worlds": ``paper`` is also a
planner)."""

import os
import typing

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from drake_adaptive.benchmarks.compare import SUITE_NAMES, SUITES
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
    scored_fast = False
    times = []
    names = [SUITE_NAMES.get(s, s) for s in suites]
    for k, planner in enumerate(planners):
        offsets = x - 0.4 + width * (k + 0.5)
        for o, suite in zip(offsets, suites):
            entry = by.get((suite, planner))
            if not entry:
                continue
            color = cmap(k % 10)
            success = entry.get("success")
            barn = entry.get("barn_success") if suite == "barn" else None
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
            if "barn" not in suites:
                if entry.get("mean_dv") is not None:
                    dx.bar(o, entry["mean_dv"], width, color=color)
                continue
            score = entry.get("mean_barn_score") if suite == "barn" else None
            if score is not None:
                dx.bar(o, score, width, color=color)
            fast = (entry.get("mean_barn_score_2ms") if suite == "barn"
                    else None)
            if fast is not None:
                dx.plot(o, fast, "D", color="black", ms=4, zorder=3,
                        clip_on=False)
                scored_fast = True
    for axis, label in (
            (ax, "success (%)"),
            (bx, "mean path / shortest way for the body"),
            (cx, "mean time to arrive (s)"),
            (dx, "mean BARN score" if "barn" in suites
             else "mean |dv| a tick (m/s)")):
        axis.set_xticks(x, names)
        axis.set_ylabel(label)
    ax.set_ylim(0, 116)
    ax.set_yticks([0, 20, 40, 60, 80, 100])
    ax.set_title("reached, of the worlds not proved unreachable"
                 + ("; red 'Nc': N runs collided" if collided else ""),
                 fontsize=10)
    bx.axhline(1.0, color="gray", lw=0.8, ls=":")
    bx.set_title("path over the shortest way, runs that reached" + (
        " (crossings: over the straight way)" if "crossing" in suites
        else ""), fontsize=10)
    if times:
        cx.set_yscale("log")
        cx.set_ylim(min(times) / 2.0, max(times) * 2.0)
    cx.set_title("time to arrive, runs that reached (log scale)",
                 fontsize=10)
    if "barn" in suites:
        # The BARN suite's bars alone, centred: the other suites have no
        # score.
        at = x[suites.index("barn")]
        dx.set_xticks([at], [SUITE_NAMES["barn"]])
        dx.set_xlim(at - 0.6, at + 0.6)
        dx.set_ylim(0, 0.55)
        dx.set_title("BARN score on the BARN worlds: the optimal time over "
                     "the time taken,\nthat time held within 2 to 8 optimal "
                     "times; 0 for a failure", fontsize=10)
    else:
        dx.set_title("wheel smoothness: mean change of wheel speed a tick",
                     fontsize=10)
    handles = [Patch(color=cmap(k % 10)) for k in range(len(planners))]
    labels = list(planners)
    if any(t.get("barn_success") is not None and t["suite"] == "barn"
           for t in table):
        handles.append(Line2D([], [], marker="_", color="black", ls="",
                              ms=9, mew=1.5))
        labels.append("BARN's success (within 1 m, no collision, 100 s)")
    if scored_fast:
        handles.append(Line2D([], [], marker="D", color="black", ls="",
                              ms=4))
        labels.append("BARN score, optimal time at 2 m/s (bars: at the "
                      "robot's v_max)")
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
