"""The ``drake-adaptive`` command line."""

import argparse
import glob
import json
import os
import sys
import time

from drake_adaptive.scenario import ScenarioError, load_scenario

PAPER_SCENARIOS = ("fig7_four_squares", "fig8_u_shapes",
                   "fig9_cluttered_maze", "fig10_mixed_shapes")


def _scenario_dir() -> str:
    """The scenarios/ folder of the source tree (or the working folder's)."""
    here = os.path.dirname(os.path.abspath(__file__))
    for candidate in (os.path.join(here, os.pardir, "scenarios"),
                      os.path.join(os.getcwd(), "scenarios")):
        if os.path.isdir(candidate):
            return os.path.normpath(candidate)
    return "scenarios"


def paper_scenario_paths() -> list[str]:
    folder = _scenario_dir()
    return [os.path.join(folder, name + ".yaml") for name in PAPER_SCENARIOS]


class BadInput(Exception):
    """Input the command cannot use: exit status 2, one line on stderr."""


def _load(path):
    try:
        return load_scenario(path)
    except ScenarioError as e:
        raise BadInput(str(e)) from None


def _starts(scenario, start, path):
    if start is None:
        return list(range(len(scenario.starts)))
    if not 0 <= start < len(scenario.starts):
        raise BadInput(f"{path}: --start {start}: the scenario has "
                       f"{len(scenario.starts)} start(s), 0..."
                       f"{len(scenario.starts) - 1}")
    return [start]


def _progress(message):
    print(message, file=sys.stderr, flush=True)


def _table(rows):
    header = ("scenario", "start", "outcome", "sim_time_s", "path_m",
              "min_clearance_m", "ticks", "wall_s")
    lines = [header]
    for r in rows:
        lines.append((r["scenario"], str(r["start_index"]), r["outcome"],
                      f"{r['sim_time']:.1f}", f"{r['path_length']:.2f}",
                      f"{r['min_clearance']:.3f}", str(r["ticks"]),
                      f"{r['wall_time']:.2f}"))
    widths = [max(len(line[i]) for line in lines) for i in range(len(header))]
    return "\n".join("  ".join(cell.ljust(w) for cell, w in zip(line, widths))
                     .rstrip() for line in lines)


def cmd_simulate(args) -> int:
    from drake_adaptive.simulate import simulate
    paths = args.scenarios or paper_scenario_paths()
    jobs = []
    for path in paths:
        scenario = _load(path)
        jobs += [(scenario, k) for k in _starts(scenario, args.start, path)]
    rows, results = [], []
    for n, (scenario, k) in enumerate(jobs, 1):
        began = time.perf_counter()
        result = simulate(scenario, k, t_max=args.t_max)
        results.append(result)
        row = result.summary()
        rows.append(row)
        if args.json:
            print(json.dumps(row), flush=True)
        if not args.quiet:
            _progress(f"[{n}/{len(jobs)}] {scenario.name} start {k}: "
                      f"{result.outcome} ({time.perf_counter() - began:.1f}"
                      " s)")
    if not args.json:
        print(_table(rows))
    if args.plot_dir:
        from drake_adaptive.plotting import write_scenario_figures
        write_scenario_figures(jobs, results, args.plot_dir)
    return 0 if all(r["outcome"] == "reached" for r in rows) else 1


def cmd_bench(args) -> int:
    from drake_adaptive.bench import bench_start
    paths = args.scenarios or paper_scenario_paths()
    rows = []
    for path in paths:
        scenario = _load(path)
        for k in _starts(scenario, None, path):
            row = bench_start(scenario, k, repeats=args.repeats)
            rows.append(row)
            if args.json:
                print(json.dumps(row.summary()), flush=True)
            else:
                print(f"{row.scenario:22s} start {k}  {row.outcome:9s} "
                      f"{row.ticks:6d} ticks  {row.us_per_tick:7.1f} us/tick"
                      f"  {row.real_time_factor:7.0f}x real time", flush=True)
    if not args.json and rows:
        import statistics
        per_tick = statistics.median(r.us_per_tick for r in rows)
        worst = max(r.us_per_tick for r in rows)
        factor = statistics.median(r.real_time_factor for r in rows)
        print(f"median over runs: {per_tick:.1f} us/tick, "
              f"{factor:.0f}x real time; slowest run {worst:.1f} us/tick")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="drake-adaptive",
        description="The Wai & Liu adaptive path planner as Drake systems.")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("simulate", help="simulate scenario starts")
    p.add_argument("scenarios", nargs="*", metavar="SCENARIO.yaml",
                   help="scenario files (default: the four paper worlds)")
    p.add_argument("--start", type=int, default=None,
                   help="simulate only start K (0-based)")
    p.add_argument("--json", action="store_true",
                   help="one JSON object per run per line")
    p.add_argument("--t-max", type=float, default=None,
                   help="override the scenario's t_max (s)")
    p.add_argument("--plot-dir", default=None,
                   help="also write one trajectory figure per scenario here")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("bench", help="time the paper suite")
    p.add_argument("scenarios", nargs="*", metavar="SCENARIO.yaml")
    p.add_argument("--repeats", type=int, default=3,
                   help="runs per start; medians are reported")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_bench)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except BadInput as e:
        print(f"drake-adaptive: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
