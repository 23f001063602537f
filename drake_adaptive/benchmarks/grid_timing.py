"""What the grid search (:mod:`~drake_adaptive.geometry.grid`) costs where
it runs: the echo map's path search inside ``extended`` (every second of
every run) and the reachability check (once per BARN world and body).

``python -m drake_adaptive.benchmarks.grid_timing FOLDER [--worlds
0:48:4]`` runs ``extended`` on those BARN worlds, keeps the inputs of every
path search it made, times each search again (the median of 5 repeats),
then times the reachability of each world at bodies 0.2 and 0.335 m; it
prints medians (these machines are shared and noisy).
"""

import argparse
import contextlib
import statistics
import time


@contextlib.contextmanager
def recorded_searches():
    """Within the block, every ``plan_path`` call of ``extended`` is kept
    as (echo map, start, goal, keyword arguments) in the list yielded."""
    from drake_adaptive.planners import extended
    calls, original = [], extended.plan_path

    def recording(echo_map, start, goal, **options):
        calls.append((echo_map, tuple(map(float, start[:2])),
                      tuple(map(float, goal[:2])), options))
        return original(echo_map, start, goal, **options)
    extended.plan_path = recording
    try:
        yield calls
    finally:
        extended.plan_path = original


def median_search_ms(calls, repeats: int = 5) -> float:
    """The median over ``calls`` of each search's median time (ms)."""
    from drake_adaptive.planners._echo_map import plan_path
    per_call = []
    for echo_map, start, goal, options in calls:
        times = []
        for _ in range(repeats):
            began = time.perf_counter()
            plan_path(echo_map, start, goal, **options)
            times.append(time.perf_counter() - began)
        per_call.append(statistics.median(times))
    return 1e3 * statistics.median(per_call)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folder", help="a folder of BARN worlds")
    parser.add_argument("--worlds", default="0:48:4",
                        help="start:stop:step of the world indices")
    args = parser.parse_args(argv)
    from drake_adaptive.benchmarks.barn import run_barn_world
    from drake_adaptive.worlds.barn import load_barn_scenario
    from drake_adaptive.worlds.reachability import reachability
    indices = range(*map(int, args.worlds.split(":")))
    with recorded_searches() as calls:
        for index in indices:
            run_barn_world(args.folder, index, planner="extended",
                           check_reachability=False)
    median_search_ms(calls[:1], repeats=1)  # compiled or loaded now
    print(f"echo map: {len(calls)} searches on {len(indices)} worlds, "
          f"plan_path median {median_search_ms(calls):.3f} ms")
    for body in (0.2, 0.335):
        times = []
        for index in indices:
            scenario = load_barn_scenario(args.folder, index,
                                          body_radius=body)
            began = time.perf_counter()
            reachability(scenario)
            times.append(time.perf_counter() - began)
        print(f"reachability at body {body} m: median "
              f"{statistics.median(times):.2f} s a world")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
