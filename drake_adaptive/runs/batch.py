"""Runs many seeded random worlds in parallel processes and counts the
outcomes.

Each world is simulated in a worker process (Python threads would share
one interpreter lock, and Drake's ``MonteCarloSimulation`` takes no
parallelism argument in Python). A run that raises is recorded with outcome
``error`` and the exception, so that every seed ends with an outcome.
"""

import collections
import dataclasses
import multiprocessing
import os
import time
import traceback
import typing

from drake_adaptive.runs.simulate import OUTCOMES
from drake_adaptive.worlds.random_worlds import WorldOptions, noisy, random_world

ERROR = "error"
"""Outcome of a run that raised instead of ending (a bug, never expected)."""

ALL_OUTCOMES = OUTCOMES + (ERROR,)


@dataclasses.dataclass
class WorldRun:
    """One world's run, in plain values (it crosses a process boundary)."""

    seed: int
    outcome: str
    reason: str
    sim_time: float = 0.0
    min_clearance: float = float("nan")
    goal_miss: float = float("nan")
    """True distance from the robot to the object at the end (m)."""
    wall_time: float = 0.0


def run_world(seed: int, options: WorldOptions, with_noise: bool) -> WorldRun:
    """Builds and simulates the world of ``seed``; never raises."""
    from drake_adaptive.runs.simulate import simulate
    began = time.perf_counter()
    try:
        scenario = random_world(seed, options,
                                noise=noisy(seed) if with_noise else None)
        result = simulate(scenario)
        return WorldRun(
            seed=seed, outcome=result.outcome, reason=result.reason,
            sim_time=result.sim_time, min_clearance=result.min_clearance,
            goal_miss=result.goal_miss,
            wall_time=time.perf_counter() - began)
    # pydrake raises a failed internal check as SystemExit, which is not an
    # Exception: catch it too, so the world is recorded, not the worker lost.
    except (Exception, SystemExit) as e:  # noqa: BLE001 -- reported, exit 1.
        last = traceback.extract_tb(e.__traceback__)[-1]
        return WorldRun(seed=seed, outcome=ERROR, reason=(
            f"{type(e).__name__}: {e} ({os.path.basename(last.filename)}:"
            f"{last.lineno})"), wall_time=time.perf_counter() - began)


def _run(task):
    return run_world(*task)


@dataclasses.dataclass
class Report:
    """The runs of one batch, sorted by seed."""

    runs: list[WorldRun]
    wall_time: float
    workers: int
    with_noise: bool

    @property
    def counts(self) -> dict:
        counts = collections.Counter(r.outcome for r in self.runs)
        return {outcome: counts.get(outcome, 0) for outcome in ALL_OUTCOMES}

    def failures(self) -> list[WorldRun]:
        """Every run that did not reach the object."""
        return [r for r in self.runs if r.outcome != "reached"]

    @property
    def safe(self) -> bool:
        """No collision, and every run ended with an outcome of its own."""
        counts = self.counts
        return counts["collision"] == 0 and counts[ERROR] == 0


def run_worlds(seeds: typing.Sequence[int], *, options: WorldOptions = None,
               with_noise: bool = False, workers: int = None,
               progress: typing.Callable[[int, int, WorldRun], None] = None
               ) -> Report:
    """Runs the world of every seed on ``workers`` processes (default: all
    cores; 1 runs in this process). ``progress(done, total, run)`` is called
    as each run ends, in the order they end."""
    options = options or WorldOptions()
    workers = max(1, min(workers or os.cpu_count() or 1, len(seeds) or 1))
    tasks = [(int(seed), options, with_noise) for seed in seeds]
    runs = []
    began = time.perf_counter()

    def record(run):
        runs.append(run)
        if progress:
            progress(len(runs), len(tasks), run)

    if workers == 1:
        for task in tasks:
            record(_run(task))
    else:
        # spawn: a fresh interpreter per worker, not a fork of one that has
        # Drake (and maybe threads) loaded.
        context = multiprocessing.get_context("spawn")
        with context.Pool(workers) as pool:
            for run in pool.imap_unordered(_run, tasks, chunksize=1):
                record(run)
    runs.sort(key=lambda r: r.seed)
    return Report(runs=runs, wall_time=time.perf_counter() - began,
                  workers=workers, with_noise=with_noise)
