"""The ``drake-adaptive`` command line."""

import argparse
import dataclasses
import glob
import json
import math
import os
import sys
import time

from drake_adaptive.worlds.scenario import ScenarioError, load_scenario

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


def _number(kind, minimum, *, strict):
    """An argparse type: a finite number above (or from) ``minimum``."""
    def parse(text):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"expected a number, got {text!r}") from None
        if not math.isfinite(value) or (value <= minimum if strict
                                         else value < minimum):
            relation = ">" if strict else ">="
            raise argparse.ArgumentTypeError(
                f"expected a finite number {relation} {minimum:g}, got "
                f"{text}")
        return value
    return parse


POSITIVE = _number(float, 0.0, strict=True)
NON_NEGATIVE = _number(float, 0.0, strict=False)
COUNT = _number(int, 1, strict=False)
INDEX = _number(int, 0, strict=False)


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


def _writable_folder(path, option):
    """Makes ``path`` (a folder) or says, as bad input, why it cannot."""
    try:
        os.makedirs(path, exist_ok=True)
    except OSError as e:
        raise BadInput(f"{option} {path}: {e.strerror}") from None
    if not os.access(path, os.W_OK):
        raise BadInput(f"{option} {path}: not writable")


def _progress(message):
    print(message, file=sys.stderr, flush=True)


def _table(rows):
    header = ("scenario", "start", "outcome", "sim_time_s", "path_m",
              "min_clearance_m", "ticks", "wall_s")
    lines = [header]
    for r in rows:
        lines.append((r["scenario"], str(r["start_index"]), r["outcome"],
                      f"{r['sim_time']:.1f}", f"{r['path_length']:.2f}",
                      "-" if r["min_clearance"] is None
                      else f"{r['min_clearance']:.3f}", str(r["ticks"]),
                      f"{r['wall_time']:.2f}"))
    widths = [max(len(line[i]) for line in lines) for i in range(len(header))]
    return "\n".join("  ".join(cell.ljust(w) for cell, w in zip(line, widths))
                     .rstrip() for line in lines)


def cmd_simulate(args) -> int:
    paths = args.scenarios or paper_scenario_paths()
    jobs = []
    for path in paths:
        scenario = _load(path)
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


def cmd_random(args) -> int:
    from drake_adaptive.runs.batch import ALL_OUTCOMES, run_worlds
    from drake_adaptive.worlds.random_worlds import (
        WorldOptions, noisy, random_world, write_scenario)
    if args.count < 1:
        raise BadInput(f"--count {args.count}: must be at least 1")
    if args.workers is not None and args.workers < 1:
        raise BadInput(f"--workers {args.workers}: must be at least 1")
    options = WorldOptions()
    if args.size is not None:
        options.size = args.size
    if args.max_obstacles is not None:
        options.max_obstacles = args.max_obstacles
        options.min_obstacles = min(options.min_obstacles,
                                    args.max_obstacles)
    if args.t_max is not None:
        options.t_max = args.t_max
    if not (options.size >= 2.0 and options.t_max > 0.0
            and options.max_obstacles >= 0):
        raise BadInput("--size must be at least 2 m, --t-max positive and "
                       "--max-obstacles not negative")
    if args.save_failures:
        _writable_folder(args.save_failures, "--save-failures")
    seeds = list(range(args.seed, args.seed + args.count))
    step = max(1, args.count // 20)
    began = time.perf_counter()

    def progress(done, total, run):
        if args.quiet:
            return
        if run.outcome != "reached":
            _progress(f"  seed {run.seed}: {run.outcome}: {run.reason}")
        if done % step == 0 or done == total:
            _progress(f"[{done}/{total}] {time.perf_counter() - began:.0f} s")

    report = run_worlds(seeds, options=options, with_noise=args.noise,
                        workers=args.workers, progress=progress)
    counts = report.counts
    if args.json:
        print(json.dumps({
            "seeds": [seeds[0], seeds[-1]], "noise": args.noise,
            "counts": counts, "workers": report.workers,
            "wall_time": round(report.wall_time, 1),
            "failures": [dataclasses.asdict(r) for r in report.failures()]}))
    else:
        print(f"{len(seeds)} random worlds, seeds {seeds[0]}..{seeds[-1]}, "
              f"noise {'on' if args.noise else 'off'}, {report.workers} "
              f"workers, {report.wall_time:.0f} s")
        print("  ".join(f"{o} {counts[o]}" for o in ALL_OUTCOMES))
        for run in report.failures():
            print(f"seed {run.seed}: {run.outcome}: {run.reason}")
    if args.save_failures:
        for run in report.failures():
            scenario = random_world(run.seed, options, noise=noisy(
                run.seed) if args.noise else None)
            write_scenario(scenario, os.path.join(
                args.save_failures, f"{scenario.name}.yaml"))
    return 0 if report.safe else 1


def _output_path(path, suffixes, what):
    """Refuses an output path with the wrong suffix or no folder to go in."""
    if os.path.splitext(path)[1].lower() not in suffixes:
        raise BadInput(f"-o {path}: {what} must end in "
                       f"{', '.join(suffixes)}")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise BadInput(f"-o {path}: no such folder {folder}")


def _simulate_jobs(jobs, t_max, quiet, each=None):
    """Simulates (scenario, start) jobs in order with a progress line per
    run on stderr; ``each(result)`` is called as each run ends."""
    from drake_adaptive.runs.simulate import simulate
    results = []
    for n, (scenario, k) in enumerate(jobs, 1):
        began = time.perf_counter()
        results.append(simulate(scenario, k, t_max=t_max))
        if each is not None:
            each(results[-1])
        if not quiet:
            _progress(f"[{n}/{len(jobs)}] {scenario.name} start {k}: "
                      f"{results[-1].outcome} "
                      f"({time.perf_counter() - began:.1f} s)")
    return results


def _simulate_starts(scenario, starts, t_max, quiet):
    return _simulate_jobs([(scenario, k) for k in starts], t_max, quiet)


def cmd_plot(args) -> int:
    figure_types = (".png", ".svg", ".pdf")
    _output_path(args.output, figure_types, "the figure")
    if args.time_series:
        _output_path(args.time_series, figure_types, "--time-series")
    scenario = _load(args.scenario)
    starts = _starts(scenario, args.start, args.scenario)
    results = _simulate_starts(scenario, starts, args.t_max, args.quiet)
    from drake_adaptive.viz.plotting import (
        MIN_PHASE, plot_time_series, plot_trajectories, plt)
    min_phase = MIN_PHASE if args.min_phase is None else args.min_phase
    figure = plot_trajectories(scenario, results, min_phase=min_phase)
    figure.savefig(args.output, dpi=130)
    plt.close(figure)
    print(args.output)
    if args.time_series:
        figure = plot_time_series(scenario, results[0], min_phase=min_phase)
        figure.savefig(args.time_series, dpi=130)
        plt.close(figure)
        print(args.time_series)
    return 0


def cmd_diagram(args) -> int:
    from drake_adaptive.runs.diagram import build_diagram
    from drake_adaptive.viz.graph import GraphvizNotFound, write_graph
    _output_path(args.output, (".dot", ".gv", ".svg", ".png", ".pdf"),
                 "the graph")
    path = args.scenario or paper_scenario_paths()[0]
    scenario = _load(path)
    start = _starts(scenario, args.start, path)[0] if (
        args.start is not None) else 0
    diagram = build_diagram(scenario, start, log=not args.no_log)
    try:
        written = write_graph(diagram, args.output,
                              max_depth=args.max_depth)
    except GraphvizNotFound as e:
        dot_path = os.path.splitext(args.output)[0] + ".dot"
        print(dot_path)
        print(f"drake-adaptive: {e}; wrote the DOT text to {dot_path} but "
              f"not {args.output}", file=sys.stderr)
        return 1
    for written_path in written:
        print(written_path)
    return 0


def cmd_animate(args) -> int:
    _output_path(args.output, (".html",), "the animation")
    if not args.speed > 0.0:
        raise BadInput(f"--speed {args.speed}: must be positive")
    scenario = _load(args.scenario)
    start = _starts(scenario, args.start, args.scenario)[0] if (
        args.start is not None) else 0
    (result,) = _simulate_starts(scenario, [start], args.t_max, args.quiet)
    from drake_adaptive.viz.animation import check_in_chromium, write_html
    write_html(scenario, result, args.output, speed=args.speed,
               progress=not args.quiet)
    print(args.output)
    if args.check:
        report = check_in_chromium(args.output)
        print(json.dumps(report))
        return 0 if report["ok"] else 1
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
    p.add_argument("--t-max", type=POSITIVE, default=None,
                   help="override the scenario's t_max (s)")
    p.add_argument("--plot-dir", default=None,
                   help="also write one trajectory figure per scenario here")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("bench", help="time the paper suite")
    p.add_argument("scenarios", nargs="*", metavar="SCENARIO.yaml")
    p.add_argument("--repeats", type=COUNT, default=3,
                   help="runs per start; medians are reported")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_bench)

    p = sub.add_parser(
        "random", help="simulate seeded random worlds in parallel",
        description="Simulates the random worlds of seeds SEED..SEED+N-1 "
        "(drake_adaptive.worlds.random_worlds) in parallel processes and counts the "
        "outcomes. Every run that does not reach the object is listed with "
        "its seed. Exit status 1 if any run collided or raised.")
    p.add_argument("-n", "--count", type=COUNT, default=100,
                   help="number of worlds (default 100)")
    p.add_argument("--seed", type=INDEX, default=0,
                   help="seed of the first world (default 0)")
    p.add_argument("--workers", type=COUNT, default=None,
                   help="processes (default: all cores)")
    p.add_argument("--noise", action="store_true",
                   help="range noise, missed echoes and odometry drift "
                   "(random_worlds.noisy), seeded by the world's seed")
    p.add_argument("--save-failures", metavar="DIR", default=None,
                   help="write each world that did not reach as a scenario "
                   "file in DIR")
    p.add_argument("--size", type=POSITIVE, default=None,
                   help="world side (m, default 6)")
    p.add_argument("--max-obstacles", type=COUNT, default=None,
                   help="most obstacles per world (default 8)")
    p.add_argument("--t-max", type=POSITIVE, default=None,
                   help="simulated time per run (s, default 1500)")
    p.add_argument("--json", action="store_true",
                   help="one JSON object with the counts and failures")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=cmd_random)

    p = sub.add_parser(
        "plot", help="paper-style trajectory figure of a scenario",
        description="Simulates every start of SCENARIO (or --start K) and "
        "draws them on one figure: obstacles, the path coloured by mode, "
        "the switches between sustained phases lettered a, b, c, ..., the "
        "robot and its sonar rays at the start and at each switch.")
    p.add_argument("scenario", metavar="SCENARIO.yaml")
    p.add_argument("-o", "--output", required=True, metavar="FILE",
                   help="figure file: .png, .svg or .pdf")
    p.add_argument("--start", type=int, default=None,
                   help="only start K (0-based)")
    p.add_argument("--time-series", metavar="FILE", default=None,
                   help="also write the time series of the first run drawn")
    p.add_argument("--min-phase", type=NON_NEGATIVE, default=None,
                   help="shortest phase (s) whose start is lettered "
                   "(default 2)")
    p.add_argument("--t-max", type=POSITIVE, default=None,
                   help="override the scenario's t_max (s)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=cmd_plot)

    p = sub.add_parser(
        "diagram", help="the closed loop's Drake diagram as a graph",
        description="Writes GetGraphvizString() of the diagram built for "
        "SCENARIO (default: the first paper world) as DOT and, for .svg, "
        ".png or .pdf, renders it with Graphviz's dot. Without dot the DOT "
        "is still written and the exit status is 1.")
    p.add_argument("scenario", nargs="?", metavar="SCENARIO.yaml")
    p.add_argument("-o", "--output", required=True, metavar="FILE",
                   help=".dot, .svg, .png or .pdf")
    p.add_argument("--start", type=int, default=None,
                   help="start K (0-based; default 0)")
    p.add_argument("--no-log", action="store_true",
                   help="leave out the four VectorLogSinks")
    p.add_argument("--max-depth", type=INDEX, default=None,
                   help="depth of nested diagrams to draw")
    p.set_defaults(func=cmd_diagram)

    p = sub.add_parser(
        "animate", help="replay a run in Meshcat, saved as one HTML file",
        description="Simulates one start and writes its Meshcat replay as "
        "a self-contained HTML file that plays in a browser with no "
        "server.")
    p.add_argument("scenario", metavar="SCENARIO.yaml")
    p.add_argument("-o", "--output", required=True, metavar="FILE.html")
    p.add_argument("--start", type=int, default=None,
                   help="start K (0-based; default 0)")
    p.add_argument("--speed", type=POSITIVE, default=10.0,
                   help="playback speed, times real time (default 10)")
    p.add_argument("--t-max", type=POSITIVE, default=None,
                   help="override the scenario's t_max (s)")
    p.add_argument("--check", action="store_true",
                   help="open the file in headless Chromium and report "
                   "(exit 1 on script errors or an empty scene)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=cmd_animate)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:  # argparse: --help (0) or a bad argument (2)
        return e.code if isinstance(e.code, int) else 2
    try:
        return args.func(args)
    except BadInput as e:
        # One line per problem (a scenario may have several).
        for line in str(e).splitlines() or [""]:
            print(f"drake-adaptive: error: {line}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
