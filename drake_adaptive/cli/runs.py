"""``simulate`` and ``bench``: the paper's runs, one by one."""

import json
import os
import sys

from drake_adaptive.cli._common import (
    COUNT, MIN_REALTIME_RATE, REALTIME_RATE, BadInput, _load,
    _simulate_jobs, _starts, _writable_folder, add_command, add_option,
    paper_scenario_paths, progress_of)
from drake_adaptive.loop.diagram import ROBOTS
from drake_adaptive.planners import planner_names

_COLUMNS = (
    ("scenario", lambda r: r["scenario"]),
    ("start", lambda r: f"S{r['start_index'] + 1}"),
    ("outcome", lambda r: r["outcome"]),
    ("sim_time_s", lambda r: f"{r['sim_time']:.1f}"),
    ("path_m", lambda r: f"{r['path_length']:.2f}"),
    ("min_clearance_m", lambda r: _metres(r["min_clearance"])),
    ("goal_miss_m", lambda r: _metres(r["goal_miss"])),
    ("ticks", lambda r: str(r["ticks"])),
    ("wall_s", lambda r: f"{r['wall_time']:.2f}"),
)
"""The simulate table: one row per run, from its ``simulate --json`` view
(:data:`~drake_adaptive.loop.rows.SIMULATE_COLUMNS`).
``goal_miss_m`` is the true distance to the object at the end."""


def _metres(x):
    return "-" if x is None else f"{x:.3f}"


def _table(rows):
    lines = [tuple(name for name, _ in _COLUMNS)]
    lines += [tuple(cell(r) for _, cell in _COLUMNS) for r in rows]
    widths = [max(len(line[i]) for line in lines)
              for i in range(len(_COLUMNS))]
    return "\n".join("  ".join(cell.ljust(w) for cell, w in zip(line, widths))
                     .rstrip() for line in lines)


def cmd_simulate(args) -> int:
    paths = args.scenarios or paper_scenario_paths()
    jobs = []
    for path in paths:
        scenario = _load(path, args.set, args.planner)
        jobs += [(scenario, k) for k in _starts(scenario, args.start, path)]
    if args.plot_dir:
        _writable_folder(args.plot_dir, "--plot-dir")
        from drake_adaptive.cli.viz import plan_plot_dir
        figure_plan = plan_plot_dir(jobs, args.plot_dir, force=args.force,
                                    robot=args.robot)
    from drake_adaptive.loop.rows import SIMULATE_COLUMNS

    def report(result):
        if args.json:
            print(json.dumps(result.row().as_dict(SIMULATE_COLUMNS),
                             allow_nan=False), flush=True)

    options = _run_options(args)
    results = _simulate_jobs(jobs, args.t_max, progress_of(args, len(jobs)),
                             report, **options)
    rows = [result.row().as_dict(SIMULATE_COLUMNS) for result in results]
    if not args.json:
        print(_table(rows), flush=True)
    if args.plot_dir:
        from drake_adaptive.viz.figures import write_scenario_figures
        write_scenario_figures(jobs, results, args.plot_dir,
                               plan=figure_plan, force=args.force,
                               progress=not args.quiet, robot=args.robot)
    if args.meshcat:
        return _keep_serving()
    return 0 if all(r["outcome"] == "reached" for r in rows) else 1


def _keep_serving() -> int:
    """After the runs, the Meshcat view stays until Ctrl-C: a run of a
    second or two has ended before a browser opens the link, and a server
    that has closed shows nothing. Exit status 0 when Ctrl-C ends the
    viewing (as the line says to); a viewing session's status is not the
    runs' (their outcomes are in the table above)."""
    import time
    try:
        # The URL stays the one said before the runs (said once). Said
        # inside the try: a Ctrl-C right after it still ends the viewing.
        print("Meshcat: the runs are over; still serving the view at the "
              "URL above until Ctrl-C", file=sys.stderr, flush=True)
        while True:
            # Short sleeps: Ctrl-C may reach one of Meshcat's threads, and
            # Python runs the handler only once the main thread wakes.
            time.sleep(0.25)
    except KeyboardInterrupt:
        print("Meshcat: stopped", file=sys.stderr, flush=True)
        return 0


def _run_options(args) -> dict:
    """``simulate``'s robot, live view and real-time rate, from the
    command line."""
    from pydrake.systems.analysis import SimulatorConfig
    options = {"robot": args.robot}
    rate = args.realtime_rate
    if args.meshcat:
        from drake_adaptive.viz.animation import quiet_meshcat
        meshcat = quiet_meshcat()
        # The URL once, ours, on stderr (so that --json stays one object per
        # line): Drake's INFO line is filtered.
        print(f"Meshcat: {meshcat.web_url()}", file=sys.stderr, flush=True)
        options["meshcat"] = meshcat
        # A live view is watched: at real time unless asked otherwise (as
        # fast as possible, a paper run is over in a second).
        rate = 1.0 if rate is None else rate
    if rate is not None:
        options["simulator_config"] = SimulatorConfig(
            target_realtime_rate=rate)
    return options


def cmd_bench(args) -> int:
    from drake_adaptive.benchmarks.timing import bench_start, drake_floor
    if args.barn:
        from drake_adaptive.cli.barn import parse_worlds
        from drake_adaptive.benchmarks.barn import missing_worlds
        # Refused now, not after the suite's minute.
        args.barn_worlds = parse_worlds(args.barn_worlds, "--barn-worlds")
        if not os.path.isdir(args.barn):
            raise BadInput(f"--barn {args.barn}: no such folder")
        missing = missing_worlds(args.barn, args.barn_worlds)
        if missing:
            raise BadInput(f"--barn {args.barn}: {len(missing)} of "
                           f"{len(args.barn_worlds)} worlds missing "
                           "(world_K.world or path_files/path_K.npy), K = "
                           f"{', '.join(map(str, missing[:10]))}")
    paths = args.scenarios or paper_scenario_paths()
    rows = []
    # Drake's floor first and last, so that a load change during the suite
    # shows as a spread; the median of both runs' medians is reported.
    jobs = []
    for path in paths:
        scenario = _load(path)
        jobs += [(scenario, k) for k in _starts(scenario, None, path)]
    # A bar over the starts and the two floors, on stderr: the table's
    # lines stay on stdout, one per start.
    with progress_of(args, len(jobs) + 2, "step") as shown:
        floors = [drake_floor(repeats=args.repeats)]
        shown.update()
        for scenario, k in jobs:
            row = bench_start(scenario, k, repeats=args.repeats)
            rows.append(row)
            if args.json:
                print(json.dumps(row.as_dict()), flush=True)
            else:
                shown.write_out(row.line())
            shown.update()
        floors.append(drake_floor(repeats=args.repeats))
        shown.update()
    import statistics
    floor = statistics.median(floors)
    if rows:
        per_tick = statistics.median(r.us_per_tick for r in rows)
        worst = max(r.us_per_tick for r in rows)
        factor = statistics.median(r.real_time_factor for r in rows)
        if args.json:
            print(json.dumps({"drake_floor_us_per_tick": round(floor, 2),
                              "floor_runs": [round(f, 2) for f in floors],
                              "median_us_per_tick": round(per_tick, 2),
                              "ratio_to_floor": round(per_tick / floor, 2)}))
        else:
            print(f"median over runs: {per_tick:.1f} us/tick, "
                  f"{factor:.0f}x real time; slowest run {worst:.1f} us/tick")
            print(f"Drake's floor (four trivial Python systems, same loop, "
                  f"10 Hz, same loggers): {floor:.1f} us/tick "
                  f"(before/after the suite: {floors[0]:.1f}/"
                  f"{floors[1]:.1f}); the runs cost {per_tick / floor:.2f}x "
                  "the floor")
    if args.large:
        _bench_large(args)
    if args.multibody:
        _bench_multibody(args)
    if args.barn:
        _bench_barn(args)
    if args.rings:
        _bench_rings(args)
    return 0


def _bench_rings(args) -> None:
    from drake_adaptive.benchmarks.ring_cost import ring_cost, ring_cost_line
    from drake_adaptive.worlds.paper_scenarios import paper_scenarios
    # The cluttered maze: walls on every side of the run.
    scenario = paper_scenarios()[2]
    for row in ring_cost(scenario):
        print(json.dumps({"ring_cost": row}) if args.json
              else ring_cost_line(row), flush=True)


def _bench_multibody(args) -> None:
    from drake_adaptive.benchmarks.timing import multibody_cost
    path = next(p for p in paper_scenario_paths()
                if "fig7" in os.path.basename(p))
    cost = multibody_cost(_load(path), 1, repeats=args.repeats)
    if args.json:
        print(json.dumps({"multibody_cost": {
            k: v for k, v in cost.items() if k != "walls"}}), flush=True)
        return
    print(f"multibody fig7 S2, {cost['sim_time']:g} s: the loop "
          f"{cost['loop_s']:.2f} s wall, the plant alone (constant wheel "
          f"command) {cost['plant_alone_s']:.2f} s: {cost['ratio']:.2f}x "
          f"(medians of {cost['repeats']})", flush=True)


def _bench_barn(args) -> None:
    from drake_adaptive.benchmarks.barn_cost import barn_cost
    from drake_adaptive.benchmarks.peers import available
    worlds = args.barn_worlds
    planners = ["extended"] + (["navground-hl"] if available() else [])
    cost = barn_cost(args.barn, worlds, planners=planners,
                     repeats=args.repeats)
    if args.json:
        print(json.dumps({"barn_cost": cost}), flush=True)
        return
    for name, row in cost["planners"].items():
        print(f"BARN {name:14s} median {row['median_wall_s']:.3f} s wall, "
              f"{row['median_cpu_s']:.3f} s CPU a run over {row['runs']} "
              f"runs ({len(worlds)} worlds x {args.repeats})",
              flush=True)
    for name, ratio in cost["ratios"].items():
        print(f"BARN {name} / {planners[-1]}: {ratio['wall']:.2f}x wall, "
              f"{ratio['cpu']:.2f}x CPU (medians, the same worlds in turn)")


def _bench_large(args) -> None:
    from drake_adaptive.benchmarks.timing import LARGE_CASES, bench_large_world
    rows = {}
    for name in LARGE_CASES:
        row = rows[name] = bench_large_world(name, repeats=args.repeats)
        if args.json:
            print(json.dumps(row), flush=True)
        else:
            print(f"{name:28s} kernels {row['kernels_s']:4.2f} s  load "
                  f"{row['load_s']:6.2f} s  build {row['build_s']:5.2f} s  "
                  f"peak {row['rss_peak_mb']:6.0f} "
                  f"MB (imports {row['rss_before_mb']:.0f})  "
                  f"{row['us_per_tick']:6.1f} us/tick over {row['ticks']} "
                  f"ticks ({row['outcome']})", flush=True)
            if row.get("load_refused"):
                print(f"  (the file was refused: {row['load_refused']}; "
                      "built from memory)", flush=True)
    if not args.json:
        for big, small in (("10,000 circles, 316 m", "10 circles, 10 m"),
                           ("10,000 boxes, 316 m", "10 boxes, 10 m")):
            if big not in rows or small not in rows:
                continue
            print(f"{big} / {small}: "
                  f"{rows[big]['us_per_tick'] / rows[small]['us_per_tick']:.2f}"
                  "x per tick")


def register(sub) -> None:
    """Adds this module's subcommands to ``sub``."""
    p = add_command(sub, "simulate", cmd_simulate,
                    help="simulate scenario starts")
    p.add_argument("scenarios", nargs="*", metavar="SCENARIO.yaml",
                   help="scenario files (default: the four paper worlds)")
    add_option(p, "--start",
               help="simulate only start K: 1 for S1 (as the figures)")
    add_option(p, "--json", help="one JSON object per run per line")
    add_option(p, "--t-max")
    add_option(p, "--set")
    p.add_argument("--plot-dir", default=None,
                   help="also write one trajectory figure per scenario "
                   "and a time series per run here (names made safe)")
    add_option(p, "--force", help="replace existing figures in --plot-dir")
    add_option(p, "--quiet")
    add_option(p, "--verbose")
    add_option(p, "--planner", choices=planner_names(), default=None,
               help="planner kind (default: the scenario's planner_kind, "
               "paper); see 'drake-adaptive planners'")
    p.add_argument("--robot", choices=ROBOTS, default="kinematic",
                   help="kinematic: eq. (2) integrated exactly (default); "
                   "multibody: the shipped SDFormat robot rolling on its "
                   "wheels in a MultibodyPlant (1 ms steps: a paper run "
                   "takes a minute or two, not a second or two)")
    p.add_argument("--meshcat", action="store_true",
                   help="show each run live in Meshcat while it simulates, "
                   "at real time unless --realtime-rate says otherwise; the "
                   "URL is printed on stderr, and after the runs the view "
                   "stays until Ctrl-C (exit status 0; 'animate' writes a "
                   "replay to a file)")
    p.add_argument("--realtime-rate", type=REALTIME_RATE, default=None,
                   metavar="R", help="simulate at most R times real time, "
                   f"R = 0 or R >= {MIN_REALTIME_RATE:g} (0: as fast as "
                   "possible; default: 1 with --meshcat, else as fast as "
                   "possible)")

    p = add_command(sub, "bench", cmd_bench,
                    help="time the paper suite against Drake's floor "
                    "(and, with --large, large worlds)")
    p.add_argument("scenarios", nargs="*", metavar="SCENARIO.yaml")
    p.add_argument("--repeats", type=COUNT, default=3,
                   help="runs per start (per large world: fresh processes); "
                   "medians are reported")
    p.add_argument("--large", action="store_true",
                   help="also time worlds of 10 to 10,000 obstacles: load, "
                   "build, peak memory, cost per tick (a few minutes)")
    add_option(p, "--barn", help="also time BARN runs of DIR: extended "
               "against navground HL (where installed), world by world in "
               "turn, reachability decided before; median wall and CPU time "
               "a run and their ratio")
    p.add_argument("--multibody", action="store_true",
                   help="also time the multibody robot's loop against its "
                   "plant alone driven by a constant wheel command (fig. 7 "
                   "S2, 20 simulated seconds)")
    add_option(p, "--barn-worlds", default="0:300:24",
               help="BARN indices for --barn (default 0:300:24)")
    p.add_argument("--rings", action="store_true",
                   help="also time each named sensor ring (paper8, ring16, "
                   "laser270) on the cluttered maze: SonarRing, "
                   "SceneGraphSonarRing and extended's step a tick")
    add_option(p, "--json")
    add_option(p, "--quiet")
