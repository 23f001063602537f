"""``simulate`` and ``bench``: the paper's runs, one by one."""

import json

from drake_adaptive.cli._common import (
    COUNT, POSITIVE, _load, _simulate_jobs, _starts, _table,
    _writable_folder, paper_scenario_paths)
from drake_adaptive.planners import planner_names


def cmd_simulate(args) -> int:
    paths = args.scenarios or paper_scenario_paths()
    jobs = []
    for path in paths:
        scenario = _load(path)
        if args.planner is not None:
            scenario.planner_kind = args.planner
        jobs += [(scenario, k) for k in _starts(scenario, args.start, path)]
    if args.plot_dir:
        _writable_folder(args.plot_dir, "--plot-dir")
    def report(result):
        if args.json:
            print(json.dumps(result.summary(), allow_nan=False), flush=True)

    results = _simulate_jobs(jobs, args.t_max, args.quiet, report)
    rows = [result.summary() for result in results]
    if not args.json:
        print(_table(rows))
    if args.plot_dir:
        from drake_adaptive.viz.plotting import write_scenario_figures
        write_scenario_figures(jobs, results, args.plot_dir)
    return 0 if all(r["outcome"] == "reached" for r in rows) else 1


def cmd_bench(args) -> int:
    from drake_adaptive.runs.bench import bench_start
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


def register(sub) -> None:
    """Adds this module's subcommands to ``sub``."""
    p = sub.add_parser("simulate", help="simulate scenario starts")
    p.add_argument("scenarios", nargs="*", metavar="SCENARIO.yaml",
                   help="scenario files (default: the four paper worlds)")
    p.add_argument("--start", type=int, default=None,
                   help="simulate only start K (0-based)")
    p.add_argument("--json", action="store_true",
                   help="one JSON object per run per line")
    p.add_argument("--t-max", type=POSITIVE, default=None,
                   help="override the scenario's t_max (s)")
    p.add_argument("--plot-dir", default=None,
                   help="also write one trajectory figure per scenario here")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.add_argument("--planner", choices=planner_names(), default=None,
                   help="planner kind (default: the scenario's "
                   "planner_kind, paper); see 'drake-adaptive planners'")
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("bench", help="time the paper suite")
    p.add_argument("scenarios", nargs="*", metavar="SCENARIO.yaml")
    p.add_argument("--repeats", type=COUNT, default=3,
                   help="runs per start; medians are reported")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_bench)
