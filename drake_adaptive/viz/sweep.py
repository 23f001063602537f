"""Summary figures of a sweep table (``runs.csv``), one per swept
parameter, with the value on every x axis and one line per planner:

- the success rate (share of runs ``reached``), each point with its n;
- the share of every outcome, one stacked bar per planner;
- ``min_clearance`` (m): median over the runs with obstacles, a bar from
  the 25th to the 75th percentile, and the worst run dotted;
- path length (m) and time to arrive (``sim_time``, s) of the runs that
  reached: median and the 25-75 % bar. Only reached runs: a run that
  timed out or stuck says nothing of how long arriving takes, and pooling
  it would mix a planner's speed with its failures.

Rates and statistics pool every other parameter, world and seed at that
value."""

import collections
import math
import os
import re
import statistics

OUTCOME_COLOURS = {
    "reached": "#2ca02c", "missed": "#bcbd22", "stuck": "#ff7f0e",
    "timeout": "#9467bd", "collision": "#d62728", "fault": "#8c564b",
    "error": "#7f7f7f"}


PLANNER_COLOURS = ("#1f77b4", "#000000", "#e377c2", "#17becf", "#6a3d9a")
"""Planner lines: none of the outcome colours, so that a planner is not
read as an outcome."""


UNITS = {
    "m": ("robot.wheel_radius", "robot.half_axle", "robot.body_radius",
          "sonar.max_range", "sonar.mount_radius", "planner.d_n",
          "planner.l", "planner.d_s", "planner.d_s_min",
          "planner.goal_tolerance", "planner.leave_margin",
          "planner.reverse_after", "noise.range_sigma"),
    "s": ("t_max", "planner.dt", "planner.forget_after",
          "planner.replan_period", "planner.min_follow", "sonar.period",
          "controller.period"),
    "m/s": ("robot.v_max", "planner.v_c"),
    "m/s²": ("robot.a_max",),
}
"""The unit of each swept field an axis may name (a field ending in
``_deg`` is in degrees); a field not listed is drawn without one (a count,
a probability, a multiple of the body radius, a switch)."""

_UNIT_OF = {field: unit for unit, fields in UNITS.items()
            for field in fields}


def axis_label(parameter) -> str:
    """``planner.d_s (m)``: the swept field with its unit."""
    if not parameter:
        return "all runs"
    unit = "°" if parameter.endswith("_deg") else _UNIT_OF.get(parameter)
    return f"{parameter} ({unit})" if unit else parameter


LINE_STYLES = ("-", "--", "-.", ":")
MARKERS = ("o", "s", "^", "D", "v")
"""Each planner's line its own dash and marker as well as its colour:
two planners with the same rates would otherwise draw one line over the
other."""


def _value_key(text):
    try:
        return (0, float(text), text)
    except ValueError:
        return (1, 0.0, text)


def _safe(name):
    return re.sub(r"[^A-Za-z0-9_.-]", "_", name)


def figure_names(parameters) -> list:
    """The file names :func:`write_sweep_figures` writes."""
    return [f"summary_{_safe(p)}.png" for p in parameters] or [
        "summary.png"]


def _number(value) -> float:
    """A row's number as a float; NaN where not measured (None)."""
    return math.nan if value is None else float(value)


def _value(row, parameter) -> str:
    """The row's value of swept ``parameter`` as its table cell reads
    ("" for all runs pooled)."""
    return dict(row.overrides).get(parameter, "") if parameter else ""


def _spread(samples):
    """(25th percentile, median, 75th percentile, minimum) of ``samples``;
    NaNs where there are none."""
    samples = [s for s in samples if math.isfinite(s)]
    if not samples:
        return (math.nan,) * 4
    q1, median, q3 = statistics.quantiles(samples, n=4, method="inclusive"
                                          ) if len(samples) > 1 else (
        samples[0],) * 3
    return q1, median, q3, min(samples)


METRICS = (
    ("min_clearance", "min clearance (m)", "all runs with obstacles", False),
    ("path_length", "path length (m)", "reached runs", True),
    ("sim_time", "time to arrive (s)", "reached runs", True),
)
"""The table columns drawn against each value: (column, axis label,
which runs, whether only reached runs count)."""


def write_sweep_figures(rows, parameters, folder) -> list:
    """Writes one PNG per swept parameter (``summary.png`` when nothing is
    swept) into ``folder``; returns their paths."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    paths = []
    for parameter in parameters or [None]:
        fig = plot_sweep_summary(rows, parameter)
        name = f"summary_{_safe(parameter)}.png" if parameter else \
            "summary.png"
        path = os.path.join(folder, name)
        if os.path.islink(path):
            raise ValueError(f"{path}: is a symbolic link; figures are not "
                             "written through links")
        from drake_adaptive.viz.outputs import save_figure
        save_figure(fig, path, force=True, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths


def plot_sweep_summary(rows, parameter=None):
    """The summary figure of ``rows`` (a sweep's
    :class:`~drake_adaptive.loop.rows.RunRow`, as its table reads back:
    :func:`~drake_adaptive.engine.sweep.table_row`) against
    ``parameter`` (a swept column; None: all runs pooled). Its panels, in
    reading order: success rate, min clearance, outcomes; path length,
    time to arrive, the keys. Returns the figure."""
    import matplotlib.pyplot as plt
    planners = sorted({r.planner for r in rows})
    outcomes = [o for o in OUTCOME_COLOURS if any(
        r.outcome == o for r in rows)]
    outcomes += sorted({r.outcome for r in rows} - set(outcomes))
    colours = {p: PLANNER_COLOURS[k % len(PLANNER_COLOURS)]
               for k, p in enumerate(planners)}
    values = sorted({_value(r, parameter) for r in rows}, key=_value_key)
    counts = collections.defaultdict(collections.Counter)
    groups = collections.defaultdict(list)
    for r in rows:
        key = (r.planner, _value(r, parameter))
        counts[key][r.outcome] += 1
        groups[key].append(r)
    fig, grid = plt.subplots(2, 3, figsize=(14, 7.6),
                             constrained_layout=True)
    rate_ax, clearance_ax, outcome_ax = grid[0]
    path_ax, time_ax, note_ax = grid[1]
    x = list(range(len(values)))
    # Planners side by side within a value, so bars do not hide
    # each other.
    width = 0.8 / max(1, len(planners))

    def offset(j):
        return [xi - 0.4 + width * (j + 0.5) for xi in x]

    for j, planner in enumerate(planners):
        totals = [sum(counts[(planner, v)].values()) for v in values]
        rates = [counts[(planner, v)]["reached"] / t if t else float(
            "nan") for v, t in zip(values, totals)]
        rate_ax.plot(x, rates, marker=MARKERS[j % len(MARKERS)],
                     linestyle=LINE_STYLES[j % len(LINE_STYLES)],
                     markersize=7 - j, label=planner,
                     color=colours[planner])
        for xi, rate, total in zip(x, rates, totals):
            # Stacked per planner: two planners' points often meet.
            rate_ax.annotate(f"n={total}", (xi, rate), fontsize=7,
                             textcoords="offset points",
                             xytext=(0, 6 + 9 * j), ha="center",
                             color=colours[planner])
        for (column, label, _, reached_only), ax in zip(
                METRICS, (clearance_ax, path_ax, time_ax)):
            stats = [_spread(_number(getattr(r, column)) for r in groups[
                (planner, v)] if not reached_only
                or r.outcome == "reached") for v in values]
            q1, median, q3, worst = zip(*stats)
            xs = offset(j) if len(planners) > 1 else x
            # Bars, not a band: a band has no width at one value.
            ax.errorbar(xs, median, yerr=[
                [m - a for m, a in zip(median, q1)],
                [b - m for m, b in zip(median, q3)]],
                marker=MARKERS[j % len(MARKERS)],
                linestyle=LINE_STYLES[j % len(LINE_STYLES)],
                capsize=3, color=colours[planner], label=planner)
            if column == "min_clearance":
                ax.plot(xs, worst, linestyle=":", marker="v",
                        markersize=4, color=colours[planner])
    # To 1.0 with room for the n= labels (stacked per planner), never the
    # 1.2 that read as a rate above one: the axis ticks stop at 1.
    rate_ax.set_ylim(-0.05, 1.0 + 0.04 * (1 + len(planners)))
    rate_ax.set_yticks([0.0, 0.2, 0.4, 0.6, 0.8, 1.0])
    rate_ax.set_ylabel("success rate (reached / runs)")
    rate_ax.set_title("success rate" + (f" ({planners[0]})"
                                        if len(planners) == 1 else ""))
    for (column, label, which, _), ax in zip(
            METRICS, (clearance_ax, path_ax, time_ax)):
        ax.set_ylabel(label)
        # Two short lines: one line ran into the next panel's title.
        ax.set_title(f"{label.split(' (')[0]}: median, bars 25–75 %\n"
                     f"{which}" + ("; dotted: worst run"
                                   if column == "min_clearance" else ""),
                     fontsize=9)
    clearance_ax.axhline(0.0, color="#d62728", linewidth=0.8)
    for j, planner in enumerate(planners):
        bottom = [0.0] * len(values)
        for outcome in outcomes:
            share = []
            for v in values:
                total = sum(counts[(planner, v)].values())
                share.append(counts[(planner, v)][outcome] / total
                             if total else 0.0)
            outcome_ax.bar(offset(j), share, width * 0.95,
                           bottom=bottom,
                           color=OUTCOME_COLOURS.get(outcome, "#17becf"),
                           label=outcome if j == 0 else None,
                           edgecolor="white", linewidth=0.5)
            bottom = [b + s for b, s in zip(bottom, share)]
    outcome_ax.set_ylim(0, 1.0)
    outcome_ax.set_ylabel("share of runs")
    outcome_ax.set_title("outcomes" + (
        f" (bars: {', '.join(planners)})" if len(planners) > 1 else ""))
    # The sixth panel holds the keys: outcomes and planners.
    note_ax.axis("off")
    keys = note_ax.legend(*outcome_ax.get_legend_handles_labels(),
                          title="outcome", loc="upper left", fontsize=8,
                          frameon=False)
    if len(planners) > 1:
        note_ax.add_artist(keys)
        note_ax.legend(*rate_ax.get_legend_handles_labels(),
                       title="planner", loc="upper right", fontsize=8,
                       frameon=False)
    note_ax.text(0.0, 0.0, "Each value pools every other parameter, "
                 "world and seed.\nClearance: body disk to nearest "
                 "obstacle, true geometry\n(below 0: a collision). Path "
                 "and time: reached runs only.", fontsize=8,
                 color="#444444", transform=note_ax.transAxes,
                 va="bottom")
    for ax in (rate_ax, clearance_ax, outcome_ax, path_ax, time_ax):
        ax.set_xticks(x)
        ax.set_xticklabels(values)
        ax.set_xlabel(axis_label(parameter))
        ax.grid(axis="y", alpha=0.3)
    fig.suptitle(f"{len(rows)} runs" + (
        f", by {axis_label(parameter)}" if parameter else ""))
    return fig
