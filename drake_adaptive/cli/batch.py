"""``random``: seeded random worlds on the batch engine (local processes or
a Dask cluster).

Exit status, the same rule as ``simulate``: 0 when every run reached the
object, 1 when any did not (missed, collision, stuck, timeout, fault,
error), 2 for bad input (or a cluster that cannot run the batch), 130 after
Ctrl-C and 143 after SIGTERM (the summary of what finished is printed
first, and every failure found so far is already saved).
"""

import json
import os
import re
import signal

from drake_adaptive.cli._common import (
    COUNT, INDEX, POSITIVE, BadInput, _progress, _writable_folder,
    add_engine_options, add_command, add_option, progress_of)

NOISE_SEED_MAX = 2**32 - 1
"""``noise.seed``'s range (validation.py): ``--noise`` seeds the noise by
the world's seed."""

INTERRUPT_STATUS = {signal.SIGINT: 130, signal.SIGTERM: 143}


def cap_workers(requested, tasks, scheduler, quiet):
    """The local workers to start: one per core at most (a simulation is
    one busy thread; more processes than cores only share them) and one
    per task at most. Says so on stderr when the request is cut."""
    if scheduler is not None:
        if requested is not None and not quiet:
            _progress(f"note: --workers {requested} ignored: the cluster "
                      f"at {scheduler} has its own workers")
        return None
    cores = os.cpu_count() or 1
    wanted = requested or cores
    workers = max(1, min(wanted, cores, tasks))
    if requested is not None and workers < requested and not quiet:
        why = ("the tasks" if tasks < min(requested, cores)
               else f"the {cores} cores of this machine; use --scheduler "
               "for a cluster")
        _progress(f"note: --workers {requested}: starting {workers} "
                  f"({why})")
    return workers


class FailureSaver:
    """Writes each failed world as a scenario file when it is found; never
    replaces a file unless ``force``."""

    PATTERN = re.compile(r"random_(\d+)\.yaml$")

    def __init__(self, folder, force):
        self.folder = folder
        self.force = force
        self.saved = []

    def check(self, first, count):
        """Refuses (bad input) a folder that already holds a file this
        batch may write, unless ``force``."""
        if self.force:
            return
        clash = sorted(
            name for name in os.listdir(self.folder)
            if (m := self.PATTERN.fullmatch(name))
            and first <= int(m.group(1)) < first + count)
        if clash:
            more = f" and {len(clash) - 1} more" if len(clash) > 1 else ""
            raise BadInput(
                f"--save-failures {self.folder}: already holds {clash[0]}"
                f"{more} from an earlier batch of these seeds; choose "
                "another folder or add --force to replace them")

    def save(self, scenario) -> str:
        from drake_adaptive.worlds.random_worlds import scenario_text
        path = os.path.join(self.folder, f"{scenario.name}.yaml")
        text = (f"# Replay: drake-adaptive simulate {path}\n"
                + scenario_text(scenario))
        # Written aside, then linked in place: a reader (or an interrupt)
        # never sees half a file, and os.link refuses to replace one.
        temp = os.path.join(self.folder, f".{scenario.name}.{os.getpid()}"
                            ".tmp")
        with open(temp, "w") as f:
            f.write(text)
        try:
            if self.force:
                os.replace(temp, path)
            else:
                path = _link_unique(temp, path)
        finally:
            if os.path.exists(temp):
                os.unlink(temp)
        self.saved.append(path)
        return path


def _link_unique(temp, path):
    """Links ``temp`` at ``path``, or at ``path`` with ``-2``, ``-3``...
    if a file appeared there since :meth:`FailureSaver.check`."""
    stem, ext = os.path.splitext(path)
    for n in range(1, 1000):
        target = path if n == 1 else f"{stem}-{n}{ext}"
        try:
            os.link(temp, target)
            return target
        except FileExistsError:
            continue
    raise OSError(f"{path}: no free name")


def options_from(args):
    from drake_adaptive.worlds.random_worlds import WorldOptions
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
    # The options' own bounds (e.g. at most MAX_RANDOM_OBSTACLES), named by
    # the option that set them.
    options_of = {"WorldOptions.size": "--size",
                  "WorldOptions.t_max": "--t-max",
                  "WorldOptions.max_obstacles": "--max-obstacles"}
    for problem in options.problems():
        field, _, message = problem.partition(": ")
        raise BadInput(f"{options_of.get(field, field)}: {message}")
    return options


def cmd_random(args) -> int:
    """Simulates the random worlds of seeds SEED..SEED+N-1
    (drake_adaptive.worlds.random_worlds) on local worker processes or a Dask
    cluster and counts the outcomes. Every run that does not reach the object
    is listed with its seed. Exit status: 0 if every run reached the object,
    1 if any did not, 2 for bad input, 130 after Ctrl-C and 143 after SIGTERM
    (the runs that finished are summarised and their failures saved)."""
    from drake_adaptive.engine.batch import (
        BatchError, BatchInterrupted, random_tasks, run_batch)
    from drake_adaptive.planners import planner_names
    from drake_adaptive.worlds.random_worlds import noisy, random_world
    # --count and --workers are COUNTs: argparse has refused 0 already.
    last = args.seed + args.count - 1
    if args.noise and last > NOISE_SEED_MAX:
        raise BadInput(
            f"--seed {args.seed}: with --noise the seeds seed the noise, "
            f"which takes 0..{NOISE_SEED_MAX}; the last seed would be "
            f"{last}")
    if args.planner not in planner_names():
        raise BadInput(f"--planner {args.planner}: unknown (known: "
                       f"{', '.join(planner_names())})")
    options = options_from(args)
    saver = None
    if args.save_failures:
        _writable_folder(args.save_failures, "--save-failures")
        saver = FailureSaver(args.save_failures, args.force)
        saver.check(args.seed, args.count)
    workers = cap_workers(args.workers, args.count, args.scheduler,
                          args.quiet)
    shown = progress_of(args, args.count)

    def each(row):
        seed = int(row.world.rsplit("_", 1)[1])
        if row.outcome != "reached":
            if saver is not None:
                saver.save(random_world(seed, options, noise=noisy(
                    seed) if args.noise else None))
            shown.say(f"  seed {seed}: {row.outcome}: {row.reason}")

    tasks = random_tasks(args.seed, args.count, options=options,
                         with_noise=args.noise)
    if args.planner != "paper":
        import dataclasses
        tasks = (dataclasses.replace(t, planner=args.planner) for t in tasks)
    status = None
    try:
        report = run_batch(tasks, workers=workers, scheduler=args.scheduler,
                           progress=shown, on_result=each, total=args.count,
                           keep_rows=False)
    except BatchInterrupted as e:
        report, status = e.report, INTERRUPT_STATUS[e.signum]
    except BatchError as e:
        raise BadInput(str(e)) from None
    _summary(args, report, saver)
    if status is not None:
        return status
    return 0 if report.counts.get("reached", 0) == report.done else 1


def _summary(args, report, saver):
    counts = report.outcome_counts()
    failures = sorted(report.failures, key=lambda r: r.world)
    first, last = args.seed, args.seed + args.count - 1

    def seed_of(row):
        return int(row.world.rsplit("_", 1)[1])

    if args.json:
        print(json.dumps({
            "seeds": [first, last], "noise": args.noise,
            "planner": args.planner, "done": report.done,
            "interrupted": report.interrupted, "counts": counts,
            "workers": report.workers,
            "wall_time": round(report.wall_time, 1),
            "failures": [dict(seed=seed_of(r), outcome=r.outcome,
                              reason=r.reason, sim_time=r.sim_time,
                              min_clearance=r.min_clearance,
                              goal_miss=r.goal_miss, wall_time=r.wall_time)
                         for r in sorted(failures, key=seed_of)],
            "saved": saver.saved if saver else []}, default=str))
        return
    head = (f"{args.count} random worlds, seeds {first}..{last}, noise "
            f"{'on' if args.noise else 'off'}, {report.workers} workers, "
            f"{report.wall_time:.0f} s")
    if report.interrupted:
        head += (f"; interrupted ({report.interrupted}) after {report.done}"
                 f" of {args.count} runs")
    print(head)
    print("  ".join(f"{o} {n}" for o, n in counts.items()))
    from drake_adaptive.engine.progress import fit
    for row in sorted(failures, key=seed_of):
        # Within 100 columns (--json holds every reason whole).
        print(fit(f"seed {seed_of(row)}: {row.outcome}: {row.reason}"))
    if saver and saver.saved:
        print(f"{len(saver.saved)} failure(s) saved in {saver.folder}")


def register(sub) -> None:
    """Adds this module's subcommands to ``sub``."""
    p = add_command(sub, "random", cmd_random,
                    help="simulate seeded random worlds in parallel")
    p.add_argument("-n", "--count", type=COUNT, default=100,
                   help="number of worlds (default 100)")
    p.add_argument("--seed", type=INDEX, default=0,
                   help="seed of the first world (default 0)")
    add_engine_options(p)
    add_option(p, "--planner", help="planner kind (default paper)")
    p.add_argument("--noise", action="store_true",
                   help="range noise, missed echoes and odometry drift "
                   "(random_worlds.noisy), seeded by the world's seed "
                   f"(seeds 0..{NOISE_SEED_MAX})")
    p.add_argument("--save-failures", metavar="DIR", default=None,
                   help="write each world that did not reach as a scenario "
                   "file in DIR as soon as it is found")
    add_option(p, "--force", help="with --save-failures: replace files of "
               "the same seeds left in DIR by an earlier batch")
    p.add_argument("--size", type=POSITIVE, default=None,
                   help="world side (m, default 6)")
    p.add_argument("--max-obstacles", type=COUNT, default=None,
                   help="most obstacles per world (default 8)")
    add_option(p, "--t-max", help="simulated time per run (s, default 1500)")
    add_option(p, "--json",
               help="one JSON object with the counts and failures")
    add_option(p, "--quiet")
    add_option(p, "--verbose", help="also a line per failed run on stderr")
