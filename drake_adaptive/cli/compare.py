"""``crossing`` and ``compare``: robots crossing a circle, and every
planner on every benchmark suite; their runs on the batch engine (local
processes or a Dask cluster, ``--scheduler``).

Ctrl-C or SIGTERM: the table of what finished is printed (``compare``
writes no files for a batch cut short) and the exit status is 130 or 143.
"""

import datetime
import json
import os
import time

from drake_adaptive.cli._common import (
    INDEX, BadInput, _progress, _writable_folder, add_engine_options,
    add_command, add_option, bad_input, parse_integer, progress_of,
    report_bad_input)


def _planners(text):
    from drake_adaptive.benchmarks.peers import benchmark_planners
    known = benchmark_planners()
    names = known if text in (None, "all") else [
        p.strip() for p in text.split(",") if p.strip()]
    unknown = [p for p in names if p not in known]
    if unknown or not names:
        raise BadInput(f"--planners {text}: unknown {', '.join(unknown)}; "
                       f"known: {', '.join(known)}")
    return names


MAX_ROBOTS = 24
"""Most robots in one crossing. The ring is 2 m in radius (12.6 m round)
and a body 0.4 m across: 24 leave 0.12 m between neighbours at the start;
more do not fit (and 1000 ran on past 120 s)."""

MAX_ROTATIONS = 100
"""Most rotations of the ring per robot count."""

MAX_RANDOM = 100_000
"""Most random worlds in one ``compare`` (its rows are kept in memory;
the ``random`` command streams, and has no such bound)."""


def _counts(text, option):
    from drake_adaptive.cli.barn import parse_worlds
    try:
        if ":" in text and text.count(":") == 1:
            a, b = (parse_integer(x) for x in text.split(":"))
            values = range(a, b + 1)  # 2:6 is 2..6, both ends included
        else:
            values = parse_worlds(text, option, limit=MAX_ROBOTS)
    except (ValueError, BadInput):
        raise BadInput(f"{option} {text[:60]!r}: expected N, N,N or A:B") \
            from None
    # min and max of a range would walk it: a sorted list or a range,
    # its ends are its bounds.
    values = sorted(values) if isinstance(values, list) else values
    if not len(values) or values[0] < 1:
        raise BadInput(f"{option} {text!r}: at least one robot")
    if values[-1] > MAX_ROBOTS:
        raise BadInput(f"{option} {text!r}: at most {MAX_ROBOTS} robots "
                       "fit on the crossing's ring")
    return list(values)


def _check_rotations(rotations):
    if rotations > MAX_ROTATIONS:
        raise BadInput(f"--rotations {rotations}: at most {MAX_ROTATIONS}")


def _run(tasks, args, on_result, shown=None):
    """The rows of ``tasks`` on the engine, and the exit status of an
    interrupt (None when the batch ended). ``shown``: the batch's
    :class:`~drake_adaptive.engine.progress.Progress` (default: the
    command's, of ``tasks``)."""
    from drake_adaptive.cli.batch import INTERRUPT_STATUS, cap_workers
    from drake_adaptive.engine.batch import BatchError, BatchInterrupted
    from drake_adaptive.benchmarks.compare import rows_of, run_tasks
    workers = cap_workers(args.workers, len(tasks), args.scheduler,
                          args.quiet)
    if shown is None:
        shown = progress_of(args, len(tasks))
    try:
        return run_tasks(tasks, workers=workers, scheduler=args.scheduler,
                         progress=shown, on_result=on_result), None
    except BatchInterrupted as e:
        # On stderr: stdout keeps its shape (the table, or JSON lines).
        _progress(f"interrupted ({e.report.interrupted}) after "
                  f"{e.report.done} of {len(tasks)} runs")
        return rows_of(e.report), INTERRUPT_STATUS[e.signum]
    except BatchError as e:
        raise BadInput(str(e)) from None


def cmd_crossing(args) -> int:
    """N robots on a 2 m circle drive to their antipodes, sensing one
    another through SceneGraph; robot-robot contact is a collision. Reports
    arrivals and contacts per planner."""
    from drake_adaptive.benchmarks.compare import (
        comparison_table, crossing_task, markdown)
    from drake_adaptive.loop.rows import BENCHMARK_COLUMNS
    counts = _counts(args.robots, "--robots")
    _check_rotations(args.rotations)
    planners = _planners(args.planner)
    tasks = [crossing_task(n, k, args.rotations, p)
             for p in planners for n in counts for k in range(args.rotations)]

    shown = progress_of(args, len(tasks), "crossing")

    def each(result):
        if args.json:
            for row in result:
                print(json.dumps(row.as_dict(BENCHMARK_COLUMNS),
                                 allow_nan=False), flush=True)
        arrived = sum(r.outcome == "reached" for r in result)
        shown.say(f"  {result[0].world.split('/')[0]} "
                  f"{result[0].planner}: {arrived}/{len(result)} "
                  f"arrived; " + ", ".join(
                      f"{r.world.split('/')[-1]} {r.outcome}"
                      for r in result if r.outcome != "reached"))

    rows, status = _run(tasks, args, each, shown)
    table = comparison_table(rows)
    if args.json:
        print(json.dumps({"table": table}, allow_nan=False))
    else:
        print(markdown(table))
    return 0 if status is None else status


def _reuse_note(path, note, pairs):
    names = ", ".join(f"{suite} `{planner}`" for suite, planner in pairs)
    return (f"\n\nThe rows of {names} are those of an earlier run "
            f"({_shown(path)}): {note or '(no note)'}")


def _shown(path):
    """``path`` as a note shows it: its folder's name and its own (every
    comparison file is called comparison.json)."""
    folder, name = os.path.split(os.path.abspath(path))
    return os.path.join(os.path.basename(folder), name)


def cmd_compare(args) -> int:
    """Runs every planner on the paper worlds, N random worlds, a BARN
    folder and the crossings, and writes the summary table (comparison.md),
    every row (comparison.json) and a figure (comparison.png) in --out."""
    from drake_adaptive.cli.barn import parse_worlds
    from drake_adaptive.benchmarks.barn import missing_worlds
    from drake_adaptive.benchmarks.compare import (
        SUITES, ComparisonPlan, comparison_table, write_comparison)
    from drake_adaptive.benchmarks.reuse import (
        ReuseError, reused_barn, saved_comparison)
    planners = _planners(args.planners)
    _check_rotations(args.rotations)
    if args.random > MAX_RANDOM:
        raise BadInput(f"--random {args.random}: at most {MAX_RANDOM:,} "
                       "worlds in one comparison (use the random command "
                       "for more)")
    suites = [s.strip() for s in args.suites.split(",") if s.strip()]
    if not suites or any(s not in SUITES for s in suites):
        raise BadInput(f"--suites {args.suites}: choose from "
                       f"{', '.join(SUITES)}")
    if "random" in suites and args.random < 1:
        raise BadInput(f"--random {args.random}: the random suite needs at "
                       "least one world (or leave random out of --suites)")
    worlds = []
    if "barn" in suites:
        if not args.barn:
            raise BadInput("--barn DIR: needed for the barn suite (or "
                           "leave barn out of --suites)")
        worlds = parse_worlds(args.barn_worlds, "--barn-worlds")
        missing = missing_worlds(args.barn, worlds)
        if missing:
            raise BadInput(f"{args.barn}: {len(missing)} of {len(worlds)} "
                           f"worlds missing, K = "
                           f"{', '.join(map(str, missing[:10]))}")
    _writable_folder(args.out, "--out")
    with bad_input(ReuseError):
        reused = reused_barn(args.barn_results, worlds)
    plan = ComparisonPlan(planners=planners, suites=suites,
                          random_count=args.random, barn_folder=args.barn,
                          barn_worlds=worlds,
                          done={("barn", r.planner) for r in reused},
                          robot_counts=_counts(args.robots, "--robots"),
                          rotations=args.rotations)
    earlier = []
    for path in args.reuse:
        with bad_input(ReuseError):
            rows, note = saved_comparison(path)
        taken, problems = plan.reused_rows(rows)
        if problems:
            raise BadInput("; ".join(f"--reuse {path}: {p}"
                                     for p in problems))
        if taken:
            reused += taken
            earlier.append((path, note, sorted({(r.suite, r.planner)
                                                for r in taken})))
    from drake_adaptive.engine.tables import TableError, refuse_link
    outputs = [os.path.join(args.out, f"comparison.{x}")
               for x in ("md", "json", "png")]
    with bad_input(TableError):
        for path in outputs:
            refuse_link(path)
    clash = [p for p in outputs if os.path.lexists(p)]
    if clash and not args.force:
        raise BadInput(f"--out {args.out}: {os.path.basename(clash[0])} "
                       "exists; add --force to replace the comparison "
                       "there, or choose another folder")
    with bad_input(TableError):
        cache, keys = _barn_reach(plan, args)
    tasks = plan.tasks()
    began = time.perf_counter()
    shown = progress_of(args, len(tasks))

    def each(rows):
        for row in rows:
            shown.say(f"  {row.suite} {row.world} {row.planner}: "
                      f"{row.outcome}")

    ran, status = _run(tasks, args, each, shown)
    if cache is not None:
        for row in ran:
            if row.suite == "barn" and row.world in keys:
                cache.add(keys[row.world], row)
        cache.save()
    rows = reused + ran
    if status is not None:
        _print_summaries(comparison_table(rows))
        return status
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime(
        "%Y-%m-%d %H:%M UTC")
    # Only the options of the suites that ran: --random N means nothing
    # to a comparison without random worlds.
    note = (f"Generated {stamp} by `drake-adaptive compare "
            f"--suites {','.join(suites)} --planners {','.join(planners)}"
            + (f" --random {args.random}" if "random" in suites else "")
            + (f" --barn BARN_DIR --barn-worlds {args.barn_worlds}"
               if "barn" in suites else "")
            + "".join(f" --barn-results {os.path.basename(p)}"
                      for p in args.barn_results)
            + "".join(f" --reuse {_shown(p)}" for p, _, _ in earlier)
            + (f" --robots {args.robots} --rotations {args.rotations}"
               if "crossing" in suites else "") + "`; "
            f"{len(rows)} runs, {len(ran)} of them run now in "
            f"{time.perf_counter() - began:.0f} s wall."
            + "".join(_reuse_note(p, note, pairs)
                      for p, note, pairs in earlier))
    from drake_adaptive.viz.compare import write_comparison_figure
    paths = write_comparison(rows, args.out, note=note)
    table = comparison_table(rows)
    paths["png"] = write_comparison_figure(table, args.out)
    _print_summaries(table)
    if not args.quiet:
        _progress("wrote " + ", ".join(paths.values()))
    # The rows are written; a batch given bad input says so (exit 2).
    if report_bad_input((r.world, r.outcome, r.reason) for r in ran):
        return 2
    return 0


def _print_summaries(table):
    """One line per (suite, planner) of a comparison table, within 100
    columns (every column is in comparison.md)."""
    from drake_adaptive.benchmarks.compare import SUITE_NAMES
    from drake_adaptive.benchmarks.summary import short_summary
    from drake_adaptive.engine.progress import fit
    for s in table:
        print(fit(f"{SUITE_NAMES.get(s['suite'], s['suite']):13s} "
                  f"{s['planner']:14s} "
                  f"{short_summary(s, barn=s['suite'] == 'barn')}"))


def _barn_reach(plan, args):
    """(cache, {world name: key}) of the comparison's BARN worlds, and
    ``plan.barn_reach`` filled: a world's reachability is a property of the
    world and the body, not of the planner, so it is computed once per
    batch (a first batch of reachability tasks on the engine, when more
    than one planner runs BARN) and kept in ``--out/reachability.json``
    for the next. (None, {}) without the barn suite."""
    from drake_adaptive.benchmarks.compare import reachability_task
    from drake_adaptive.benchmarks.reach_cache import ReachCache, barn_key
    from drake_adaptive.worlds.barn import barn_world_name
    running = [p for p in plan.planners if ("barn", p) not in plan.done]
    if "barn" not in plan.suites or not running or not plan.barn_worlds:
        return None, {}
    folder = os.path.abspath(plan.barn_folder)
    cache = ReachCache(args.out)
    keys = {k: barn_key(folder, k, None, ()) for k in plan.barn_worlds}
    unknown = [k for k in plan.barn_worlds if cache.get(keys[k]) is None
               and keys[k]]
    if unknown and len(running) > 1:
        if not args.quiet:
            _progress(f"reachability of {len(unknown)} BARN worlds (once "
                      f"for the {len(running)} planners)")
        tasks = [reachability_task(folder, k) for k in unknown]
        rows, status = _run(tasks, args, None,
                            progress_of(args, len(tasks), "world"))
        if status is not None:
            raise KeyboardInterrupt
        by_name = {barn_world_name(k): k for k in unknown}
        for row in rows:
            if row.outcome == "decided":
                cache.add(keys[by_name[row.world]], row)
        cache.save()
    plan.barn_reach = {k: cache.get(keys[k]) for k in plan.barn_worlds
                       if cache.get(keys[k]) is not None}
    return cache, {barn_world_name(k): keys[k] for k in plan.barn_worlds}


def register(sub) -> None:
    """Adds this module's subcommands to ``sub``."""
    p = add_command(sub, "crossing", cmd_crossing,
                    help="robots on a circle swapping to the antipodes")
    add_option(p, "--robots", help="robot counts: A:B (A..B), or N,N,... "
               "(default 2:6)")
    add_option(p, "--rotations",
               help="rotations of the ring per count (default 3)")
    add_option(p, "--planner",
               help="planner name(s), comma-separated, or 'all'")
    add_engine_options(p)
    add_option(p, "--json", help="one JSON line per robot, then the table")
    add_option(p, "--quiet")
    add_option(p, "--verbose")

    p = add_command(sub, "compare", cmd_compare,
                    help="every planner on every benchmark suite")
    add_option(p, "--out", help="output folder (no default: e.g. "
               "docs/comparison in a checkout, with --force to replace "
               "what is there)")
    add_option(p, "--force",
               help="replace comparison.md, .json and .png in --out")
    p.add_argument("--planners", default="all",
                   help="comma-separated planner names, or 'all' (default: "
                   "every planner and, where installed, navground's)")
    from drake_adaptive.benchmarks.compare import SUITES
    p.add_argument("--suites", default=",".join(SUITES),
                   help="comma-separated suites, of: paper (the four paper "
                   "worlds), random (--random N worlds), barn (the --barn "
                   "folder), crossing (--robots on a circle) "
                   f"(default {','.join(SUITES)})")
    p.add_argument("--random", type=INDEX, default=1000, metavar="N",
                   help="random worlds, seeds 0..N-1 (default 1000)")
    add_option(p, "--barn", help="BARN folder (world_K.world, path_files/)")
    add_option(p, "--barn-worlds", help="BARN indices (default 0:300:2)")
    p.add_argument("--barn-results", action="append", default=[],
                   metavar="FILE.json",
                   help="rows of an earlier 'barn --out' run to use instead "
                   "of running that planner's BARN worlds again "
                   "(repeatable)")
    p.add_argument("--reuse", action="append", default=[],
                   metavar="FILE.json",
                   help="comparison.json of an earlier compare run: every "
                   "(suite, planner) pair it holds whole for this "
                   "comparison's worlds is taken from it, not run again "
                   "(repeatable; its note goes into comparison.md)")
    add_option(p, "--robots", help="crossing robot counts (default 2:6)")
    add_option(p, "--rotations",
               help="crossing rotations per count (default 3)")
    add_engine_options(p)
    add_option(p, "--quiet")
    add_option(p, "--verbose")
