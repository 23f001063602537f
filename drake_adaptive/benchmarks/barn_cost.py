"""What a BARN run costs, ours against the peer's (the aim: a BARN run
costs at most 2× navground HL's run in the same compare).

Each world's reachability is decided once, before the timing, and handed
to every run as known (as ``compare`` and ``barn --out`` do with their
cache), so every run's row times the same things: reading the world,
looking up its reachability, building, simulating and judging
(:func:`~drake_adaptive.benchmarks.barn_inputs.barn_run`). The planners
run world by world in turn, ``repeats`` rounds, in this process, so that a
change of the machine's load falls on all of them alike. Reported: the
median of the rows' ``wall_time`` and of the process CPU time round the
same call (on a shared machine the wall time also counts the waits for a
core; the CPU time does not), and each planner's medians over the last
planner's (navground HL with the defaults).
"""

import statistics
import time
import typing

DEFAULT_PLANNERS = ("extended", "navground-hl")


def barn_cost(folder: str, indices: typing.Sequence[int], *,
              planners: typing.Sequence[str] = DEFAULT_PLANNERS,
              repeats: int = 3) -> dict:
    """Times one run of every planner of ``planners`` on every BARN world
    of ``indices``, ``repeats`` rounds. Returns ``{"planners": {name:
    {"median_wall_s", "median_cpu_s", "runs", "outcomes"}}, "ratios":
    {name: {"wall", "cpu"}}}``: each median over those of the last
    planner (the peer, with the defaults). One warm-up run per planner on
    the first world (compiled kernels, imports) is not counted."""
    from drake_adaptive.benchmarks.barn import run_barn_world
    from drake_adaptive.benchmarks.barn_inputs import load_barn_inputs
    from drake_adaptive.benchmarks.peers import is_peer, run_barn_peer
    from drake_adaptive.benchmarks.reach_cache import reach_of
    indices = [int(k) for k in indices]
    planners = list(planners)
    if not indices or not planners or repeats < 1:
        raise ValueError("barn_cost: give at least one world, one planner "
                         "and one repeat")
    reach = {}
    for k in indices:
        answer = reach_of(load_barn_inputs(folder, k, None, ())[0], None)
        reach[k] = {"reachable": answer.reachable, "certain": answer.certain,
                    "shortest_length": answer.path_length}

    def run(planner, k):
        function = run_barn_peer if is_peer(planner) else run_barn_world
        began = time.process_time()
        row = function(folder, k, planner, None, (), True, reach[k])
        return row, time.process_time() - began
    for planner in planners:
        run(planner, indices[0])
    walls = {p: [] for p in planners}
    cpus = {p: [] for p in planners}
    outcomes = {p: {} for p in planners}
    for _ in range(repeats):
        for k in indices:
            for planner in planners:
                row, cpu = run(planner, k)
                walls[planner].append(row.wall_time)
                cpus[planner].append(cpu)
                counts = outcomes[planner]
                counts[row.outcome] = counts.get(row.outcome, 0) + 1
    out = {"planners": {}, "ratios": {}}
    for p in planners:
        out["planners"][p] = {
            "median_wall_s": statistics.median(walls[p]),
            "median_cpu_s": statistics.median(cpus[p]),
            "runs": len(walls[p]), "outcomes": outcomes[p]}
    base = out["planners"][planners[-1]]
    for p in planners[:-1]:
        mine = out["planners"][p]
        out["ratios"][p] = {
            "wall": mine["median_wall_s"] / base["median_wall_s"],
            "cpu": mine["median_cpu_s"] / base["median_cpu_s"]}
    return out
