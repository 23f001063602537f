"""``random``: seeded random worlds in parallel."""

import dataclasses
import json
import os
import time

from drake_adaptive.cli._common import (
    COUNT, INDEX, POSITIVE, BadInput, _progress, _writable_folder)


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
    # The options' own bounds (e.g. at most MAX_RANDOM_OBSTACLES), named by
    # the option that set them.
    options_of = {"WorldOptions.size": "--size",
                  "WorldOptions.t_max": "--t-max",
                  "WorldOptions.max_obstacles": "--max-obstacles"}
    for problem in options.problems():
        field, _, message = problem.partition(": ")
        raise BadInput(f"{options_of.get(field, field)}: {message}")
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

def register(sub) -> None:
    """Adds this module's subcommands to ``sub``."""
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
