"""``barn``: the BARN benchmark on a folder of BARN worlds, its runs on the
batch engine (local processes or a Dask cluster).

Exit status: 0 when no run collided or raised, 1 when any did, 2 for bad
input (or a cluster that cannot run the batch; a world or path file that
cannot be read: the other worlds' rows are written and a last line names
the bad ones), 130 after Ctrl-C and 143 after SIGTERM (the table and
summary of the worlds that finished are printed first; with ``--out``
every finished world is already in ``barn_<planner>.rows.jsonl`` and a
rerun runs only the rest; the final ``.json`` and ``.png`` are written
when the batch ends).
"""

import json
import os

from drake_adaptive.cli._common import (
    POSITIVE, BadInput, _progress, _writable_folder, progress_of,
    add_engine_options, add_command, add_option, bad_input, parse_integer,
    refuse_settings, report_bad_input)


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
                parts = [parse_integer(p) for p in item.split(":")]
                if len(parts) not in (2, 3) or (len(parts) == 3
                                                and parts[2] < 1):
                    raise ValueError
                ranges.append(range(*parts))
            else:
                k = parse_integer(item)
                ranges.append(range(k, k + 1))
        except ValueError:
            raise BadInput(f"{option} {text[:60]!r}: expected K,K,... or "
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
                      {None: "-", True: "yes", False: "no"}[r.reachable],
                      {None: "-", True: "yes", False: "no"}[r.barn_success],
                      number(r.barn_time, "{:.1f}"),
                      number(r.barn_score, "{:.3f}"),
                      number(r.barn_score_2ms, "{:.3f}"),
                      number(r.mean_dv, "{:.4f}")))
    return text_table(("world", "outcome", "time_s", "path_m", "ref_m",
                       "ratio", "min_clear_m", "reachable", "barn_ok",
                       "barn_time_s", "barn_score", "barn_score_2ms",
                       "mean_dv"), lines)


def cmd_barn(args) -> int:
    """Simulates BARN worlds (DIR/world_K.world, reference paths
    DIR/path_files/path_K.npy) from the challenge's start to its goal and
    reports, per world, the outcome, time, path length, the dataset's
    reference length and their ratio, the minimum clearance (of the swept
    body), whether the goal is reachable for the robot body, BARN's own
    success (within 1 m of the goal, no collision, within 100 s) and time,
    BARN's score at the robot's v_max and at 2 m/s, and the wheel smoothness
    mean_dv (mean |dv| per tick, m/s); then the summary (success over the
    worlds not proved unreachable). The runs go on local worker processes
    or a Dask cluster (--scheduler). Exit status 1 if any run collided or
    raised, 2 on bad input (e.g. a missing world), 130 after Ctrl-C and 143
    after SIGTERM (what finished is summarised)."""
    from drake_adaptive.cli.batch import INTERRUPT_STATUS, cap_workers
    from drake_adaptive.benchmarks.barn import (
        by_index, missing_worlds, run_barn)
    from drake_adaptive.engine.batch import BatchError, BatchInterrupted
    from drake_adaptive.engine.tables import TableError
    from drake_adaptive.benchmarks.summary import short_summary, summarize
    from drake_adaptive.engine.progress import fit
    from drake_adaptive.loop.rows import BENCHMARK_COLUMNS
    from drake_adaptive.benchmarks.peers import benchmark_planners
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
    _check_robot(args)
    _check_settings(folder, indices[0], args)
    workers = cap_workers(args.workers, len(indices), args.scheduler,
                          args.quiet)
    with bad_input(TableError):
        out = _Out(args, folder, indices) if args.out else None

    def progress(run):
        if out is not None:
            out.finished(run)
        if args.json:
            print(json.dumps(run.as_dict(BENCHMARK_COLUMNS), allow_nan=False),
                  flush=True)
        shown.say(f"  {run.world}: {run.outcome} ({run.wall_time:.1f} s)"
                  + ("" if run.outcome == "reached" else f": {run.reason}"))

    interrupted = None
    todo = out.todo if out is not None else indices
    shown = progress_of(args, len(todo), "world")
    try:
        runs = run_barn(folder, todo, planner=args.planner,
                        body_radius=args.body_radius, overrides=args.set,
                        workers=workers, scheduler=args.scheduler,
                        progress=shown, on_result=progress,
                        reach=out.reach if out is not None else None,
                        robot=args.robot) if todo else []
    except BatchInterrupted as e:
        runs, interrupted = by_index(e.report.rows), e
    except BatchError as e:
        raise BadInput(str(e)) from None
    finally:
        shown.close()
        if out is not None:
            out.close()
    if out is not None:
        runs = by_index(out.earlier + runs)
    summary = summarize(runs)
    if args.json:
        print(json.dumps({"summary": summary, "planner": args.planner,
                          "robot": args.robot, "set": list(args.set)}
                         | ({"interrupted": interrupted.report.interrupted,
                             "asked": len(indices)} if interrupted else {}),
                         allow_nan=False))
    else:
        print(_table(runs))
        print(fit(f"{len(runs)} BARN worlds, {args.planner}"
                  + ("" if args.robot == "kinematic" else
                     f", robot {args.robot}")
                  + (f", {' '.join(args.set)}" if args.set else "") + ": "
                  + short_summary(summary, barn=True)))
        if summary["right_refusals"]:
            print(f"stuck or timed out in unreachable worlds (the right "
                  f"answer): {summary['right_refusals']}")
        if out is not None and out.earlier:
            print(f"{len(out.earlier)} of these from an earlier session "
                  f"({out.rows.path})")
        if interrupted:
            print(f"interrupted ({interrupted.report.interrupted}) after "
                  f"{len(runs)} of {len(indices)} worlds")
    if interrupted:
        return INTERRUPT_STATUS[interrupted.signum]
    if args.out:
        with bad_input(TableError):
            out.write_final(runs, summary)
    # Rows of the good worlds are written; a batch given bad input says
    # so (exit 2), one line naming the worlds.
    if report_bad_input(((r.world, r.outcome, r.reason) for r in runs),
                        of=len(runs)):
        return 2
    return 0 if summary["collision"] == 0 and summary["error"] == 0 else 1


def _check_robot(args) -> None:
    """``--robot multibody`` drives the shipped SDFormat robot: our
    planners only (the navground peer moves its own agent, not a plant),
    and its own body (0.2 m), not a ``--body-radius``."""
    from drake_adaptive.benchmarks.peers import is_peer
    if args.robot == "kinematic":
        return
    if is_peer(args.planner):
        raise BadInput(f"--robot {args.robot}: the navground peer "
                       f"({args.planner}) drives its own agent, not a "
                       "plant; use --robot kinematic")
    if args.body_radius is not None:
        raise BadInput(f"--robot {args.robot}: the shipped robot model's "
                       "body is 0.2 m; leave out --body-radius")


def _stem_name(args) -> str:
    """``barn_<planner>`` (kinematic) or ``barn_<planner>_<robot>``: the
    name of ``--out``'s files, so that the two robots' rows never mix."""
    return (args.planner if args.robot == "kinematic"
            else f"{args.planner}_{args.robot}")


def _check_settings(folder, index, args) -> None:
    """``--set`` and ``--body-radius`` on world ``index`` (the batch's
    worlds share their settings): every value checked before anything
    runs, the first problem as one line (exit 2)."""
    from drake_adaptive.benchmarks.barn_inputs import load_barn_inputs
    from drake_adaptive.worlds.overrides import settings_problems
    try:
        scenario, _ = load_barn_inputs(folder, index, args.body_radius, ())
    except ValueError:
        # A world that cannot be read is its own row's (bad input).
        return
    from drake_adaptive.planners import planner_names
    if args.planner in planner_names():
        # Checked for the planner that will run: a ring the paper's
        # planner refuses is extended's to read (a peer reads none).
        from drake_adaptive.engine.tasks import with_planner
        scenario = with_planner(scenario, args.planner)
    with bad_input(ValueError):
        problems = settings_problems(scenario, args.set)
    refuse_settings(args.set, problems)


class _Out:
    """``--out DIR``: the rows file (resume), the reachability cache and
    the final files, checked before anything runs."""

    def __init__(self, args, folder, indices):
        from drake_adaptive.benchmarks.barn_out import BarnRows
        from drake_adaptive.benchmarks.reach_cache import (
            ReachCache, barn_key, file_hash)
        from drake_adaptive.engine.tables import TableError, refuse_link
        from drake_adaptive.worlds.barn import barn_world_name, world_path
        _writable_folder(args.out, "--out")
        self.args = args
        self.stem = os.path.join(args.out, f"barn_{_stem_name(args)}")
        for path in (self.stem + ".json", self.stem + ".png"):
            refuse_link(path)
            if os.path.lexists(path) and not args.force:
                raise TableError(
                    f"--out {args.out}: {os.path.basename(path)} exists (a "
                    "finished batch); add --force to replace it, or choose "
                    "another folder")
        self.cache = ReachCache(args.out)
        self.rows = BarnRows(args.out, _stem_name(args), args.set,
                             args.body_radius)
        if self.rows.repaired() and not args.quiet:
            _progress(f"note: {self.rows.path}: its last line was cut "
                      "short (a batch stopped while writing it); removed, "
                      "that world runs again")
        self.hashes = {k: file_hash(world_path(folder, k)) for k in indices}
        self.keys = {k: barn_key(folder, k, args.body_radius, args.set,
                                 self.hashes[k]) for k in indices}
        self.earlier, self.todo = [], []
        for k in indices:
            stored = self.rows.finished.get(barn_world_name(k))
            if stored is not None and stored[0] == self.hashes[k]:
                self.earlier.append(stored[1])
            else:
                self.todo.append(k)
        self.reach = {k: self.cache.get(self.keys[k]) for k in self.todo
                      if self.cache.get(self.keys[k]) is not None}
        self.by_name = {barn_world_name(k): k for k in indices}

    def finished(self, run):
        k = self.by_name.get(run.world)
        if k is None:
            return
        self.rows.write(run, self.hashes[k])
        self.cache.add(self.keys[k], run)

    def close(self):
        self.rows.close()
        self.cache.save()

    def write_final(self, runs, summary):
        import matplotlib
        matplotlib.use("Agg")
        from drake_adaptive.engine.tables import write_new
        from drake_adaptive.loop.rows import BENCHMARK_COLUMNS
        from drake_adaptive.viz.barn import plot_barn
        args = self.args
        data = json.dumps({"summary": summary, "planner": args.planner,
                           "robot": args.robot, "set": list(args.set),
                           "runs": [r.as_dict(BENCHMARK_COLUMNS)
                                    for r in runs],
                           "paths": {r.world: r.path for r in runs}},
                          allow_nan=False).encode()
        write_new(self.stem + ".json", data, force=args.force,
                  option="--out")
        figure = plot_barn(runs, args.folder)
        import io
        buffer = io.BytesIO()
        figure.savefig(buffer, format="png", dpi=120)
        write_new(self.stem + ".png", buffer.getvalue(), force=args.force,
                  option="--out")
        if not args.quiet:
            _progress(f"wrote {self.stem}.json and {self.stem}.png")


def register(sub) -> None:
    """Adds this module's subcommands to ``sub``."""
    from drake_adaptive.loop.diagram import ROBOTS
    p = add_command(sub, "barn", cmd_barn,
                    help="run the BARN benchmark worlds of a folder")
    p.add_argument("folder", metavar="DIR", help="a BARN folder")
    p.add_argument("--worlds", default="0:300:2",
                   help="world indices: K,K,... or START:STOP[:STEP] "
                   "(default 0:300:2, the even half)")
    add_option(p, "--planner",
               help="planner kind (drake-adaptive planners lists them), "
               "or navground-hl / navground-orca / navground-hrvo (the "
               "navground peer, with the optional extra 'navground')")
    p.add_argument("--robot", choices=ROBOTS, default="kinematic",
                   help="kinematic: eq. (2) integrated exactly (default); "
                   "multibody: the shipped SDFormat robot rolling on its "
                   "wheels in a MultibodyPlant among the world's cylinders "
                   "(1 ms plant steps: slower; see docs/multibody.md)")
    p.add_argument("--body-radius", type=POSITIVE, default=None,
                   metavar="R", help="robot body radius (m; default the "
                   "paper robot's 0.2; 0.335 is a disk round BARN's Jackal)")
    p.add_argument("--set", action="append", default=[],
                   metavar="FIELD=VALUE",
                   help="a scenario field for every world, e.g. "
                   "planner.d_s=0.12 (repeatable)")
    add_engine_options(p)
    add_option(p, "--out", required=False, default=None,
               help="write each world's row as it finishes "
               "(barn_<planner>.rows.jsonl: a rerun resumes), the "
               "worlds' reachability (reachability.json, reused by the "
               "next batch), and at the end barn_<planner>.json (every "
               "row) and barn_<planner>.png (summary figure) in DIR")
    add_option(p, "--force", help="replace barn_<planner>.json and .png of "
               "an earlier finished batch in --out")
    add_option(p, "--json", help="one JSON line per world, then the summary")
    add_option(p, "--quiet")
    add_option(p, "--verbose")
