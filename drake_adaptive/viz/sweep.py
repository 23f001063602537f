"""Summary figures of a sweep table (``runs.csv``): for each swept
parameter, the success rate (share of runs ``reached``) against the value,
one line per planner, and the share of every outcome at each value, one
bar per planner; rates are over all the other parameters, worlds and
seeds at that value."""

import collections
import os
import re

OUTCOME_COLOURS = {
    "reached": "#2ca02c", "missed": "#bcbd22", "stuck": "#ff7f0e",
    "timeout": "#9467bd", "collision": "#d62728", "fault": "#8c564b",
    "error": "#7f7f7f"}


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


def write_sweep_figures(rows, parameters, folder) -> list:
    """Writes one PNG per swept parameter (``summary.png`` when nothing is
    swept) into ``folder``; returns their paths."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    planners = sorted({r["planner"] for r in rows})
    outcomes = [o for o in OUTCOME_COLOURS if any(
        r["outcome"] == o for r in rows)]
    outcomes += sorted({r["outcome"] for r in rows} - set(outcomes))
    paths = []
    for parameter in parameters or [None]:
        values = sorted({r[parameter] for r in rows} if parameter else {""},
                        key=_value_key)
        counts = collections.defaultdict(collections.Counter)
        for r in rows:
            counts[(r["planner"], r[parameter] if parameter else "")][
                r["outcome"]] += 1
        fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2),
                                          constrained_layout=True)
        x = range(len(values))
        for planner in planners:
            totals = [sum(counts[(planner, v)].values()) for v in values]
            rates = [counts[(planner, v)]["reached"] / t if t else float(
                "nan") for v, t in zip(values, totals)]
            left.plot(x, rates, marker="o", label=planner)
            for xi, rate, total in zip(x, rates, totals):
                left.annotate(f"n={total}", (xi, rate), fontsize=7,
                              textcoords="offset points", xytext=(0, 6),
                              ha="center")
        left.set_ylim(-0.05, 1.1)
        left.set_ylabel("success rate (reached / runs)")
        left.set_title("success rate" + (f" ({planners[0]})"
                                         if len(planners) == 1 else ""))
        width = 0.8 / max(1, len(planners))
        for j, planner in enumerate(planners):
            bottom = [0.0] * len(values)
            for outcome in outcomes:
                share = []
                for v in values:
                    total = sum(counts[(planner, v)].values())
                    share.append(counts[(planner, v)][outcome] / total
                                 if total else 0.0)
                positions = [xi - 0.4 + width * (j + 0.5) for xi in x]
                right.bar(positions, share, width * 0.95, bottom=bottom,
                          color=OUTCOME_COLOURS.get(outcome, "#17becf"),
                          label=outcome if j == 0 else None,
                          edgecolor="white", linewidth=0.5)
                bottom = [b + s for b, s in zip(bottom, share)]
        right.set_ylim(0, 1.0)
        right.set_ylabel("share of runs")
        right.set_title("outcomes" + (f" (bars: {', '.join(planners)})"
                                      if len(planners) > 1 else ""))
        right.legend(loc="center left", bbox_to_anchor=(1.0, 0.5),
                     fontsize=8)
        if len(planners) > 1:
            left.legend(fontsize=8)
        for ax in (left, right):
            ax.set_xticks(list(x))
            ax.set_xticklabels(values)
            ax.set_xlabel(parameter or "all runs")
            ax.grid(axis="y", alpha=0.3)
        fig.suptitle(f"{len(rows)} runs" + (
            f", by {parameter}" if parameter else ""))
        name = f"summary_{_safe(parameter)}.png" if parameter else \
            "summary.png"
        path = os.path.join(folder, name)
        if os.path.islink(path):
            raise ValueError(f"{path}: is a symbolic link; figures are not "
                             "written through links")
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths
