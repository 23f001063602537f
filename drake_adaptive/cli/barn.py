"""``barn``: the BARN benchmark on a folder of BARN worlds, its runs on the
batch engine (local processes or a Dask cluster).

Exit status: 0 when no run collided or raised, 1 when any did, 2 for bad
input (or a cluster that cannot run the batch), 130 after Ctrl-C and 143
after SIGTERM (the table and summary of the worlds that finished are
printed first; ``--out`` files are not written for a batch cut short).
"""

import json
import os
import sys

from drake_adaptive.cli._common import (
    POSITIVE, BadInput, _progress, _writable_folder, add_engine_options)


MAX_WORLDS = 100_000
"""Most world indices in one ``--worlds`` (BARN has 300). A range is
measured (``len(range(...))``, no list) before any index is made, so
``0:1000000000000`` is refused at once."""


def parse_worlds(text: str, option: str = "--worlds",
                 limit: int = MAX_WORLDS) -> list[int]:
    """``0,2,4`` or ``START:STOP[:STEP]`` (Python's range, STOP excluded),
    or a comma-separated mix of both; at most ``limit`` indices."""
    ranges = []
    for item in text.split(","):
        item = item.strip()
        try:
            if ":" in item:
                parts = [int(p) for p in item.split(":")]
                if len(parts) not in (2, 3) or (len(parts) == 3
                                                and parts[2] < 1):
                    raise ValueError
                ranges.append(range(*parts))
            else:
                k = int(item)
                ranges.append(range(k, k + 1))
        except ValueError:
            raise BadInput(f"{option} {text!r}: expected K,K,... or "
                           "START:STOP[:STEP], e.g. 0:300:2") from None
    total = sum(len(r) for r in ranges)
    if total > limit:
        raise BadInput(f"{option} {text!r}: {total:,} indices, more than "
                       f"the {limit:,} one batch may have")
    if not total or min(r[0] for r in ranges if len(r)) < 0:
        raise BadInput(f"{option} {text!r}: no world indices (or a "
                       "negative one)")
    return list(dict.fromkeys(k for r in ranges for k in r))


def _table(runs) -> str:
    from drake_adaptive.benchmarks.summary import text_table

    def number(x, fmt):
        import math
        return "-" if x is None or not math.isfinite(x) else fmt.format(x)
    lines = []
    for r in runs:
        lines.append((r.world, r.outcome, number(r.sim_time, "{:.1f}"),
                      number(r.path_length, "{:.2f}"),
                      number(r.reference_length, "{:.2f}"),
                      number(r.path_ratio, "{:.2f}") if r.outcome ==
                      "reached" else "-",
                      number(r.min_clearance, "{:.3f}"),
                      {None: "-", True: "yes", False: "no"}[r.reachable]))
    return text_table(("world", "outcome", "time_s", "path_m", "ref_m",
                       "ratio", "min_clear_m", "reachable"), lines)


def cmd_barn(args) -> int:
    from drake_adaptive.cli.batch import INTERRUPT_STATUS, cap_workers
    from drake_adaptive.benchmarks.barn import (
        by_index, missing_worlds, run_barn)
    from drake_adaptive.viz.barn import plot_barn
    from drake_adaptive.engine.batch import BatchError, BatchInterrupted
    from drake_adaptive.benchmarks.summary import summarize, summary_line
    from drake_adaptive.benchmarks.peers import benchmark_planners
    from drake_adaptive.benchmarks.suites import apply_overrides
    from drake_adaptive.worlds.scenario import Scenario
    folder = args.folder
    if not os.path.isdir(folder):
        raise BadInput(f"{folder}: no such folder")
    indices = parse_worlds(args.worlds)
    missing = missing_worlds(folder, indices)
    if missing:
        shown = ", ".join(str(k) for k in missing[:10])
        more = f" and {len(missing) - 10} more" if len(missing) > 10 else ""
        raise BadInput(f"{folder}: {len(missing)} of {len(indices)} worlds "
                       f"missing (world_K.world or path_files/path_K.npy), "
                       f"K = {shown}{more}")
    if args.planner not in benchmark_planners():
        raise BadInput(f"--planner {args.planner}: unknown; known: "
                       f"{', '.join(benchmark_planners())}")
    try:
        apply_overrides(Scenario(), args.set)
    except ValueError as e:
        raise BadInput(str(e)) from None
    if args.out:
        _writable_folder(args.out, "--out")
    workers = cap_workers(args.workers, len(indices), args.scheduler,
                          args.quiet)
    bar = (not args.quiet) and sys.stderr.isatty()

    def progress(run):
        if args.json:
            print(json.dumps(run.row(), allow_nan=False), flush=True)
        if not args.quiet:
            line = (f"  {run.world}: {run.outcome} ({run.wall_time:.1f} s)"
                    + ("" if run.outcome == "reached"
                       else f": {run.reason}"))
            if bar:
                from tqdm import tqdm
                tqdm.write(line, file=sys.stderr)
            else:
                _progress(line)

    interrupted = None
    try:
        runs = run_barn(folder, indices, planner=args.planner,
                        body_radius=args.body_radius, overrides=args.set,
                        workers=workers, scheduler=args.scheduler,
                        progress=bar, on_result=progress)
    except BatchInterrupted as e:
        runs, interrupted = by_index(e.report.rows), e
    except BatchError as e:
        raise BadInput(str(e)) from None
    summary = summarize(runs)
    if args.json:
        print(json.dumps({"summary": summary, "planner": args.planner,
                          "set": list(args.set)}
                         | ({"interrupted": interrupted.report.interrupted,
                             "asked": len(indices)} if interrupted else {}),
                         allow_nan=False))
    else:
        print(_table(runs))
        print(f"{len(runs)} BARN worlds, planner {args.planner}"
              + (f", {' '.join(args.set)}" if args.set else "") + ": "
              + summary_line(summary))
        if summary["right_refusals"]:
            print(f"stuck or timed out in unreachable worlds (the right "
                  f"answer): {summary['right_refusals']}")
        if interrupted:
            print(f"interrupted ({interrupted.report.interrupted}) after "
                  f"{len(runs)} of {len(indices)} worlds")
    if interrupted:
        return INTERRUPT_STATUS[interrupted.signum]
    if args.out:
        import matplotlib
        matplotlib.use("Agg")
        stem = os.path.join(args.out, f"barn_{args.planner}")
        with open(stem + ".json", "w") as f:
            json.dump({"summary": summary, "planner": args.planner,
                       "set": list(args.set),
                       "runs": [r.row() for r in runs],
                       "paths": {r.world: r.path for r in runs}}, f,
                      allow_nan=False)
        figure = plot_barn(runs, folder)
        figure.savefig(stem + ".png", dpi=120)
        if not args.quiet:
            _progress(f"wrote {stem}.json and {stem}.png")
    return 0 if summary["collision"] == 0 and summary["error"] == 0 else 1


def register(sub) -> None:
    """Adds this module's subcommands to ``sub``."""
    p = sub.add_parser(
        "barn", help="run the BARN benchmark worlds of a folder",
        description="Simulates BARN worlds (DIR/world_K.world, reference "
        "paths DIR/path_files/path_K.npy) from the challenge's start to its "
        "goal and reports, per world, the outcome, time, path length, the "
        "dataset's reference length and their ratio, the minimum clearance "
        "and whether the goal is reachable for the robot body; then the "
        "summary (success over reachable worlds). The runs go on local worker "
        "processes or a Dask cluster (--scheduler). Exit status 1 if any "
        "run collided or raised, 2 on bad input (e.g. a missing world), 130 "
        "after Ctrl-C and 143 after SIGTERM (what finished is summarised).")
    p.add_argument("folder", metavar="DIR", help="a BARN folder")
    p.add_argument("--worlds", default="0:300:2",
                   help="world indices: K,K,... or START:STOP[:STEP] "
                   "(default 0:300:2, the even half)")
    p.add_argument("--planner", default="paper",
                   help="planner kind (drake-adaptive planners lists them), "
                   "or navground-hl / navground-orca / navground-hrvo (the "
                   "navground peer, with the optional extra 'navground')")
    p.add_argument("--body-radius", type=POSITIVE, default=None,
                   metavar="R", help="robot body radius (m; default the "
                   "paper robot's 0.2; 0.335 is a disk round BARN's Jackal)")
    p.add_argument("--set", action="append", default=[],
                   metavar="FIELD=VALUE",
                   help="a scenario field for every world, e.g. "
                   "planner.d_s=0.12 (repeatable)")
    add_engine_options(p)
    p.add_argument("--out", metavar="DIR", default=None,
                   help="write barn_<planner>.json (every row) and "
                   "barn_<planner>.png (summary figure) in DIR")
    p.add_argument("--json", action="store_true",
                   help="one JSON line per world, then the summary")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=cmd_barn)
