"""The kinematic and the multibody robot side by side on the paper's runs:
regenerates docs/multibody.png (the paths overlaid, one panel per paper
world), docs/multibody.json (one summary row per run and robot) and the
table in docs/multibody.md (between its ``<!-- table -->`` markers).

    PYTHONPATH=. .venv/bin/python docs/multibody_compare.py            # paper
    PYTHONPATH=. .venv/bin/python docs/multibody_compare.py --planner extended
    PYTHONPATH=. .venv/bin/python docs/multibody_compare.py --barn 0:300:4=DIR ...

``--barn`` runs nothing: it reads the rows files
``barn_extended.rows.jsonl`` and ``barn_extended_multibody.rows.jsonl``
that ``drake-adaptive barn --out DIR`` (with and without ``--robot
multibody``) wrote, one DIR per split, and writes the
kinematic-against-physics table of docs/multibody.md (its ``<!-- table
barn -->`` markers) over the worlds both robots finished.

The multibody runs take a minute or two each (1 ms plant steps): about
15 minutes for the seven on one free core.
"""

import argparse
import json
import math
import os
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import drake_adaptive as da  # noqa: E402
from drake_adaptive.loop.rows import SIMULATE_COLUMNS  # noqa: E402
from drake_adaptive.viz.figures import draw_obstacles  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROBOTS = ("kinematic", "multibody")
STYLE = {"kinematic": dict(color="#1f5fbf", linewidth=2.6, linestyle="solid"),
         "multibody": dict(color="#d9480f", linewidth=1.4,
                           linestyle=(0, (4.0, 1.5)))}


def run_all(planner: str, log=print):
    """{(scenario name, start index, robot): SimulationResult}."""
    runs = {}
    for scenario in da.paper_scenarios():
        scenario.planner_kind = planner
        for k in range(len(scenario.starts)):
            for robot in ROBOTS:
                began = time.perf_counter()
                result = da.simulate(scenario, k, robot=robot)
                runs[scenario.name, k, robot] = result
                log(f"{scenario.name} S{k + 1} {robot}: {result.outcome} "
                    f"t = {result.sim_time:.1f} s, path "
                    f"{result.path_length:.2f} m, clearance "
                    f"{result.min_clearance:.3f} m "
                    f"({time.perf_counter() - began:.0f} s wall)")
    return runs


def draw(runs, path: str, planner: str) -> None:
    scenarios = da.paper_scenarios()
    fig, axes = plt.subplots(2, 2, figsize=(11, 11))
    for ax, scenario in zip(axes.flat, scenarios):
        draw_obstacles(ax, scenario.obstacles)
        for k, start in enumerate(scenario.starts):
            for robot in ROBOTS:
                result = runs[scenario.name, k, robot]
                ax.plot(result.poses[:, 0], result.poses[:, 1],
                        label=robot if k == 0 else None, **STYLE[robot])
            ax.plot(*start[:2], "ks", markersize=6)
            ax.annotate(f"S{k + 1}", start[:2], textcoords="offset points",
                        xytext=(6, -12), fontsize=10)
        ax.plot(*scenario.goal, marker="*", color="gold", markersize=18,
                markeredgecolor="black", linestyle="none")
        u0, v0, u1, v1 = scenario.workspace or (0, 0, 6, 6)
        ax.set_xlim(u0, u1)
        ax.set_ylim(v0, v1)
        ax.set_aspect("equal")
        ax.set_title(scenario.name)
        ax.set_xlabel("u (m)")
        ax.set_ylabel("v (m)")
        ax.grid(alpha=0.3)
        ax.legend(loc="lower right")
    fig.suptitle(f"Planner '{planner}': kinematic robot of eq. (2) (solid "
                 "blue) and the multibody robot on its wheels (dashed "
                 "orange)", fontsize=12)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def path_gap(poses, reference) -> float:
    """The farthest (m) any point of ``poses`` lies from the path
    ``reference`` (both sampled every 4 mm of travel or less, so the
    distance to the nearest sample is the distance to the path within
    2 mm)."""
    d = np.hypot(poses[:, None, 0] - reference[None, :, 0],
                 poses[:, None, 1] - reference[None, :, 1])
    return float(d.min(axis=1).max())


def table(runs) -> str:
    lines = ["| run | robot | outcome | time (s) | path (m) | "
             "clearance (m) | goal miss (m) | farthest from the kinematic "
             "path (m) |",
             "|---|---|---|---|---|---|---|---|"]
    for (name, k, robot), r in runs.items():
        clearance = (f"{r.min_clearance:.3f}"
                     if math.isfinite(r.min_clearance) else "-")
        gap = ("-" if robot == "kinematic" else
               f"{path_gap(r.poses, runs[name, k, 'kinematic'].poses):.3f}")
        lines.append(f"| {name} S{k + 1} | {robot} | {r.outcome} | "
                     f"{r.sim_time:.1f} | {r.path_length:.2f} | {clearance} "
                     f"| {r.goal_miss:.3f} | {gap} |")
    return "\n".join(lines)


def write_table(text: str, path: str, marker: str) -> None:
    with open(path) as f:
        doc = f.read()
    begin, end = f"<!-- {marker} -->", f"<!-- /{marker} -->"
    head, rest = doc.split(begin, 1)
    _, tail = rest.split(end, 1)
    with open(path, "w") as f:
        f.write(f"{head}{begin}\n{text}\n{end}{tail}")


def _barn_rows(folder, stem) -> dict:
    """{world: row} of a ``barn --out`` rows file (finished or not)."""
    with open(os.path.join(folder, f"barn_{stem}.rows.jsonl")) as f:
        lines = f.read().splitlines()[1:]  # the first is the header
    return {entry["row"]["world"]: entry["row"]
            for entry in map(json.loads, lines)}


def barn_table(folders, planner: str = "extended") -> str:
    """One row per split folder and robot over the worlds both robots
    finished (``barn --out``'s rows files, so a batch stopped early
    counts what it ran), and the worlds where their outcomes differ."""
    lines = ["| worlds | robot | reached | collision | stuck | timeout | "
             "mean time to arrive (s) | least clearance (m) | mean wall "
             "time per world (s) | outcome differs on |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for item in folders:
        name, _, folder = item.rpartition("=")
        rows = {robot: _barn_rows(folder, stem) for robot, stem in (
            ("kinematic", planner), ("multibody", f"{planner}_multibody"))}
        worlds = sorted(set(rows["kinematic"]) & set(rows["multibody"]),
                        key=lambda w: int(w.split("_")[1]))
        differ = [w for w in worlds if rows["kinematic"][w]["outcome"]
                  != rows["multibody"][w]["outcome"]]
        label = f"{name or folder} ({len(worlds)} worlds)"
        for robot, by_world in rows.items():
            runs = [by_world[w] for w in worlds]
            count = {o: sum(r["outcome"] == o for r in runs) for o in (
                "reached", "collision", "stuck", "timeout")}
            arrived = [r["sim_time"] for r in runs
                       if r["outcome"] == "reached"]
            clear = [r["min_clearance"] for r in runs
                     if r["min_clearance"] is not None]
            wall = sum(r["wall_time"] for r in runs) / max(1, len(runs))
            shown = ", ".join(f"{w.split('_')[1]} ({by_world[w]['outcome']})"
                              for w in differ)
            lines.append(
                f"| {label} | {robot} | {count['reached']} | "
                f"{count['collision']} | {count['stuck']} | "
                f"{count['timeout']} | "
                f"{sum(arrived) / len(arrived) if arrived else math.nan:.1f}"
                f" | {min(clear) if clear else math.nan:.3f} | {wall:.1f} | "
                f"{shown or '-'} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--planner", default="paper",
                        choices=da.planner_names())
    parser.add_argument("--barn", nargs="+", metavar="[LABEL=]DIR",
                        default=None,
                        help="barn --out folders (one per split) holding "
                        "both robots' batches, each optionally named: "
                        "write the BARN table only")
    args = parser.parse_args(argv)
    if args.barn:
        text = barn_table(args.barn)
        write_table(text, os.path.join(HERE, "multibody.md"), "table barn")
        print(text)
        return 0
    runs = run_all(args.planner)
    suffix = "" if args.planner == "paper" else f"_{args.planner}"
    draw(runs, os.path.join(HERE, f"multibody{suffix}.png"), args.planner)
    with open(os.path.join(HERE, f"multibody{suffix}.json"), "w") as f:
        json.dump([dict(r.row().as_dict(SIMULATE_COLUMNS), robot=robot)
                   for (_, _, robot), r in runs.items()], f, indent=1)
    text = table(runs)
    write_table(text, os.path.join(HERE, "multibody.md"),
                f"table {args.planner}")
    print(text)
    return 0 if all(r.outcome == "reached" for r in runs.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
