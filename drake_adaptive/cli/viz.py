"""``plot``, ``diagram`` and ``animate``: seeing a run.

Every output path is checked before anything is simulated or built (one
line, exit 2): the right suffix, not a folder, in a folder that exists and
can be written, not an existing file that cannot be replaced. A file the
user named with ``-o`` may be replaced; one the user did not name (the DOT
file written beside ``diagram -o X.svg``, the figures ``simulate
--plot-dir`` names after scenarios) is kept unless ``--force`` is given.
"""

import os
import stat
import sys
import tempfile

from drake_adaptive.cli._common import (
    INDEX, NON_NEGATIVE, POSITIVE, BadInput, _load, _simulate_starts,
    _starts, add_command, add_option, paper_scenario_paths, progress_of)

FIGURE_TYPES = (".png", ".svg", ".pdf")


def check_output(path, suffixes, what, *, option="-o"):
    """Refuses, as bad input, an output path that cannot be written."""
    if os.path.splitext(path)[1].lower() not in suffixes:
        raise BadInput(f"{option} {path}: {what} must end in "
                       f"{', '.join(suffixes)}")
    if os.path.islink(path):
        raise BadInput(f"{option} {path}: is a symbolic link; outputs are "
                       "not written through links")
    if os.path.isdir(path):
        raise BadInput(f"{option} {path}: is a folder; name a file in it")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise BadInput(f"{option} {path}: no such folder {folder}")
    # Tried, not asked of os.access: root passes every access check, and a
    # read-only or special file system refuses only the real write.
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as e:
        raise BadInput(f"{option} {path}: cannot write in {folder}: "
                       f"{e.strerror}") from None
    if os.path.lexists(path):
        mode = os.stat(path).st_mode if os.path.exists(path) else 0
        if not stat.S_ISREG(mode):
            raise BadInput(f"{option} {path}: exists and is not a regular "
                           f"file")
        if not os.access(path, os.W_OK):
            raise BadInput(f"{option} {path}: exists and is not writable")


def check_unnamed(paths, option, *, force):
    """Refuses to replace files the user did not name, unless ``force``,
    and to write through a link, whatever ``force``."""
    from drake_adaptive.viz.outputs import existing, linked
    links = linked(paths)
    if links:
        raise BadInput(f"{option}: {links[0]} is a symbolic link; outputs "
                       "are not written through links")
    if force:
        return
    found = existing(paths)
    if found:
        more = f" (and {len(found) - 1} more)" if len(found) > 1 else ""
        raise BadInput(f"{option}: {found[0]}{more} exists; pass --force "
                       f"to replace it")


def plan_plot_dir(jobs, folder, *, force, robot="kinematic"):
    """The figure files ``simulate --plot-dir`` will write, checked before
    any simulation: safe names inside ``folder`` (naming the planner and
    ``robot`` kind when not the paper's and kinematic), no existing file
    replaced without ``force``."""
    from drake_adaptive.viz.outputs import plan_figure_files
    plan = plan_figure_files(jobs, folder, robot=robot)
    check_unnamed([p for entry in plan for p in entry.paths],
                  f"--plot-dir {folder}", force=force)
    return plan


def cmd_plot(args) -> int:
    """Simulates every start of SCENARIO (or --start K) and draws them on one
    figure: obstacles, the path coloured by mode, the switches between
    sustained phases named S1 a, S1 b, ..., the robot and its sonar rays at
    the start and at each switch."""
    from drake_adaptive.viz.outputs import clashes
    check_output(args.output, FIGURE_TYPES, "the figure")
    if args.time_series:
        check_output(args.time_series, FIGURE_TYPES, "the time series",
                     option="--time-series")
        if clashes([args.output, args.time_series]):
            raise BadInput(f"-o {args.output} and --time-series "
                           f"{args.time_series}: name one file; the time "
                           "series would replace the figure")
    scenario = _load(args.scenario, args.set)
    starts = _starts(scenario, args.start, args.scenario)
    results = _simulate_starts(scenario, starts, args.t_max,
                               progress_of(args, len(starts)))
    from drake_adaptive.viz.figures import (
        plot_time_series, plot_trajectories, plt)
    from drake_adaptive.viz.phases import MIN_PHASE
    min_phase = MIN_PHASE if args.min_phase is None else args.min_phase
    from drake_adaptive.viz.outputs import save_figure
    figure = plot_trajectories(scenario, results, min_phase=min_phase)
    save_figure(figure, args.output, force=True)
    plt.close(figure)
    print(args.output)
    if args.time_series:
        figure = plot_time_series(scenario, results[0], min_phase=min_phase)
        save_figure(figure, args.time_series, force=True)
        plt.close(figure)
        print(args.time_series)
    return 0


def cmd_diagram(args) -> int:
    """Writes GetGraphvizString() of the diagram built for SCENARIO
    (default: the first paper world) as DOT and, for .svg, .png or .pdf,
    renders it with Graphviz's dot. Without dot the DOT is still written and
    the exit status is 1."""
    check_output(args.output, (".dot", ".gv", ".svg", ".png", ".pdf"),
                 "the graph")
    from drake_adaptive.viz.graph import (
        GraphvizNotFound, dot_path_for, write_graph)
    dot_path = dot_path_for(args.output)
    if dot_path != args.output:
        check_output(dot_path, (".dot",), "the DOT file beside it")
        check_unnamed([dot_path], f"-o {args.output}", force=args.force)
    from drake_adaptive.loop.diagram import build_diagram
    path = args.scenario or paper_scenario_paths()[0]
    scenario = _load(path, args.set)
    start = _starts(scenario, args.start, path)[0] if (
        args.start is not None) else 0
    diagram = build_diagram(scenario, start, log=not args.no_log)
    try:
        written = write_graph(diagram, args.output,
                              max_depth=args.max_depth, force=args.force)
    except GraphvizNotFound as e:
        print(dot_path)
        print(f"drake-adaptive: {e}; wrote the DOT text to {dot_path} but "
              f"not {args.output}", file=sys.stderr)
        return 1
    for written_path in written:
        print(written_path)
    return 0


def cmd_animate(args) -> int:
    """Simulates one start and writes its Meshcat replay as a
    self-contained HTML file that plays in a browser with no server."""
    check_output(args.output, (".html",), "the animation")
    if not args.speed > 0.0:
        raise BadInput(f"--speed {args.speed}: must be positive")
    scenario = _load(args.scenario, args.set)
    from drake_adaptive.viz.animation import MAX_FRAMES, frame_count
    t_max = args.t_max if args.t_max is not None else scenario.t_max
    frames = frame_count(t_max, args.speed)
    if not frames <= MAX_FRAMES:
        raise BadInput(f"--speed {args.speed:g}: a run of up to {t_max:g} s "
                       f"would be {frames:.3g} frames, more than the "
                       f"{MAX_FRAMES:,} a replay may have (--speed >= "
                       f"{t_max * 30.0 / (MAX_FRAMES - 1):.3g})")
    start = _starts(scenario, args.start, args.scenario)[0] if (
        args.start is not None) else 0
    (result,) = _simulate_starts(scenario, [start], args.t_max,
                                 progress_of(args, 1))
    from drake_adaptive.viz.animation import write_html
    write_html(scenario, result, args.output, speed=args.speed,
               progress=not args.quiet)
    print(args.output)
    return 0


def register(sub) -> None:
    """Adds this module's subcommands to ``sub``."""
    p = add_command(sub, "plot", cmd_plot,
                    help="paper-style trajectory figure of a scenario")
    p.add_argument("scenario", metavar="SCENARIO.yaml")
    add_option(p, "--output", help="figure file: .png, .svg or .pdf")
    add_option(p, "--start",
               help="only start K: 1 for S1 (the figures' numbering)")
    p.add_argument("--time-series", metavar="FILE", default=None,
                   help="also write the time series of the first run drawn")
    p.add_argument("--min-phase", type=NON_NEGATIVE, default=None,
                   help="shortest phase (s) whose start is lettered "
                   "(default 2)")
    add_option(p, "--t-max")
    add_option(p, "--set")
    add_option(p, "--quiet")

    p = add_command(sub, "diagram", cmd_diagram,
                    help="the closed loop's Drake diagram as a graph")
    p.add_argument("scenario", nargs="?", metavar="SCENARIO.yaml")
    add_option(p, "--output", help=".dot, .svg, .png or .pdf")
    add_option(p, "--start", help="start K: 1 for S1 (default 1)")
    p.add_argument("--no-log", action="store_true",
                   help="leave out the four VectorLogSinks")
    p.add_argument("--max-depth", type=INDEX, default=None,
                   help="depth of nested diagrams to draw")
    add_option(p, "--set")
    add_option(p, "--force", help="replace an existing DOT file written "
               "beside a .svg/.png/.pdf (kept by default: it was not named)")

    p = add_command(sub, "animate", cmd_animate,
                    help="replay a run in Meshcat, saved as one HTML file")
    p.add_argument("scenario", metavar="SCENARIO.yaml")
    add_option(p, "--output", metavar="FILE.html")
    add_option(p, "--start", help="start K: 1 for S1 (default 1)")
    p.add_argument("--speed", type=POSITIVE, default=10.0,
                   help="playback speed, times real time (default 10)")
    add_option(p, "--t-max")
    add_option(p, "--set")
    add_option(p, "--quiet")
