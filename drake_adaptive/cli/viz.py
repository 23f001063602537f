"""``plot``, ``diagram`` and ``animate``: seeing a run."""

import json
import os
import sys

from drake_adaptive.cli._common import (
    INDEX, NON_NEGATIVE, POSITIVE, BadInput, _load, _output_path,
    _simulate_starts, _starts, paper_scenario_paths)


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

def register(sub) -> None:
    """Adds this module's subcommands to ``sub``."""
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
