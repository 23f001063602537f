"""The comparison: every planner on every suite, one table and one figure.

Suites (each optional):

- ``paper``: the paper's worlds, every start (7 runs).
- ``random``: seeded random worlds (:mod:`~drake_adaptive.worlds.random_worlds`),
  seeds 0..N-1, noise off.
- ``barn``: the BARN worlds of a folder (:mod:`~drake_adaptive.benchmarks.barn`).
- ``crossing``: the crossings (:mod:`~drake_adaptive.benchmarks.crossing`); one
  row per robot.

Every run is judged as :func:`~drake_adaptive.loop.simulate.simulate`
judges (navground peers by :mod:`~drake_adaptive.benchmarks.peers` with the same
rules), and its world's reachability for the body is decided by
:mod:`~drake_adaptive.worlds.reachability`. The reference length is the
dataset's path for BARN, the straight way for crossings, and the grid's
shortest way for the body elsewhere.
"""

import dataclasses
import json
import os
import time
import typing

from drake_adaptive.benchmarks.summary import (
    SUMMARY_COLUMNS, format_cell, summarize)
from drake_adaptive.loop.rows import BENCHMARK_COLUMNS, RunRow
from drake_adaptive.engine.tasks import (
    BarnWorld, FileWorld, RandomWorld, Task, with_planner)
from drake_adaptive.worlds.paper_scenarios import paper_scenario_paths

SUITES = ("paper", "random", "barn", "crossing")

SUITE_NAMES = {"paper": "paper worlds", "random": "random worlds",
               "barn": "BARN worlds", "crossing": "crossings"}
"""The suites as a person reads them (``paper`` is also a planner's
name): the figure's ticks and the summary lines."""


def _scenario_run(scenario, start_index, planner, suite, world):
    """One start of ``scenario`` with ``planner`` (ours or a peer)."""
    from drake_adaptive.benchmarks.summary import error_run, from_result
    from drake_adaptive.benchmarks.peers import is_peer, run_peer_scenario
    from drake_adaptive.benchmarks.suites import suite_criteria
    from drake_adaptive.loop.simulate import simulate
    from drake_adaptive.worlds.reachability import reachability
    began = time.perf_counter()
    try:
        reach = reachability(scenario, start_index)
        if is_peer(planner):
            return run_peer_scenario(
                scenario, planner, suite=suite, world=world,
                reference_length=reach.path_length, start_index=start_index,
                reach=reach, began=began)
        scenario = with_planner(scenario, planner)
        result = simulate(scenario, start_index,
                          criteria=suite_criteria(scenario))
        return from_result(result, suite=suite, world=world,
                           planner=planner, v_max=scenario.robot.v_max,
                           reference_length=reach.path_length, began=began,
                           reach=reach)
    except (Exception, SystemExit) as e:  # noqa: BLE001 -- an error row
        return error_run(suite, world, planner, e, began)


def _paper_paths() -> list[str]:
    return list(paper_scenario_paths())


def paper_world_name(path: str, start_index: int) -> str:
    """``<file stem>/S<k>``: a paper start's name in the rows (S1 first)."""
    return f"{os.path.splitext(os.path.basename(path))[0]}/S{start_index + 1}"


def random_world_name(seed: int) -> str:
    """``seed_<seed>``: a random world's name in the rows."""
    return f"seed_{seed}"


def run_paper_start(path: str, start_index: int, planner: str
                    ) -> RunRow:
    from drake_adaptive.benchmarks.summary import error_run
    from drake_adaptive.worlds.scenario import load_scenario
    world = paper_world_name(path, start_index)
    try:
        scenario = load_scenario(path)
    except (Exception, SystemExit) as e:  # noqa: BLE001 -- an error row
        return error_run("paper", world, planner, e, time.perf_counter())
    return _scenario_run(scenario, start_index, planner, "paper", world)


def run_random_seed(seed: int, planner: str) -> RunRow:
    from drake_adaptive.worlds.random_worlds import random_world
    return _scenario_run(random_world(seed), 0, planner, "random",
                         random_world_name(seed))


def run_paper_task(task) -> RunRow:
    """The runner of a paper start's task: :func:`run_paper_start`."""
    return run_paper_start(task.world.path, task.world.start, task.planner)


def run_random_task(task) -> RunRow:
    """The runner of a random world's task: :func:`run_random_seed`."""
    return run_random_seed(task.world.seed, task.planner)


def run_crossing_task(task) -> list[RunRow]:
    """The runner of a crossing's task: one row per robot, of
    :func:`~drake_adaptive.benchmarks.crossing.run_crossing` or the
    peer's :func:`~drake_adaptive.benchmarks.peers.run_peer_crossing`."""
    from drake_adaptive.benchmarks.crossing import run_crossing
    from drake_adaptive.benchmarks.peers import is_peer, run_peer_crossing
    crossing = task.world
    function = run_peer_crossing if is_peer(task.planner) else run_crossing
    return function(crossing.robots, crossing.rotation, crossing.rotations,
                    task.planner)


def crossing_task(robots: int, rotation: int, rotations: int,
                  planner: str) -> Task:
    """The batch-engine task of one crossing."""
    from drake_adaptive.benchmarks.crossing import Crossing
    return Task(Crossing(robots=robots, rotation=rotation,
                         rotations=rotations), planner=planner,
                suite="crossing", runner=run_crossing_task)


def run_reachability_task(task) -> RunRow:
    """The runner of a reachability task: :func:`barn_reachability`."""
    return barn_reachability(task.world.folder, task.world.index)


def reachability_task(folder: str, index: int) -> Task:
    """The task of BARN world ``index``'s reachability alone."""
    return Task(BarnWorld(os.path.abspath(folder), index), planner="-",
                suite="barn-reachability", runner=run_reachability_task)


def _flat(result):
    return result if isinstance(result, list) else [result]


@dataclasses.dataclass
class ComparisonPlan:
    """What one comparison covers."""

    planners: list[str]
    suites: list[str]
    random_count: int = 1000
    barn_folder: typing.Optional[str] = None
    barn_worlds: list[int] = dataclasses.field(default_factory=list)
    robot_counts: list[int] = dataclasses.field(
        default_factory=lambda: [2, 3, 4, 5, 6])
    rotations: int = 3
    barn_reach: dict = dataclasses.field(default_factory=dict)
    """BARN index -> its reachability known already
    (:mod:`~drake_adaptive.benchmarks.reach_cache`), handed to the runs."""
    done: set = dataclasses.field(default_factory=set)
    """(suite, planner) pairs whose rows come from elsewhere (not run
    again)."""

    def worlds(self, suite: str) -> list[str]:
        """The ``world`` of every row a planner's runs of ``suite`` give."""
        from drake_adaptive.benchmarks.crossing import Crossing
        from drake_adaptive.worlds.barn import barn_world_name
        from drake_adaptive.worlds.scenario import load_scenario
        if suite == "paper":
            return [paper_world_name(path, k) for path in _paper_paths()
                    for k in range(len(load_scenario(path).starts))]
        if suite == "random":
            return [random_world_name(seed)
                    for seed in range(self.random_count)]
        if suite == "barn":
            return [barn_world_name(k) for k in self.barn_worlds]
        if suite == "crossing":
            return [f"{c.name}/r{i}" for n in self.robot_counts
                    for c in [Crossing(robots=n, rotation=k,
                                       rotations=self.rotations)
                              for k in range(self.rotations)]
                    for i in range(n)]
        raise ValueError(f"suite {suite!r}: not one of {', '.join(SUITES)}")

    def reused_rows(self, rows) -> tuple[list[RunRow], list[str]]:
        """The rows among ``rows`` (of an earlier comparison) that stand
        for whole (suite, planner) pairs of this plan: (those rows, one
        line per pair that ``rows`` holds only in part). Pairs found whole
        are added to :attr:`done`."""
        by = {}
        for row in rows:
            by.setdefault((row.suite, row.planner), {})[row.world] = row
        taken, problems = [], []
        for suite in self.suites:
            worlds = None
            for planner in self.planners:
                found = by.get((suite, planner))
                if not found or (suite, planner) in self.done:
                    continue
                worlds = worlds if worlds is not None else self.worlds(suite)
                missing = [w for w in worlds if w not in found]
                if missing:
                    problems.append(
                        f"{suite} {planner}: lacks {len(missing)} of "
                        f"{len(worlds)} runs (e.g. {missing[0]})")
                    continue
                taken += [found[w] for w in worlds]
                self.done.add((suite, planner))
        return taken, problems

    def tasks(self) -> list[Task]:
        """Every run, as a batch-engine task."""
        from drake_adaptive.benchmarks.barn import run_barn_task
        from drake_adaptive.worlds.scenario import load_scenario
        out = []
        for planner in self.planners:
            if "paper" in self.suites and ("paper", planner) not in self.done:
                for path in _paper_paths():
                    for k in range(len(load_scenario(path).starts)):
                        out.append(Task(FileWorld(path, k), planner=planner,
                                        suite="paper",
                                        runner=run_paper_task))
            if "random" in self.suites and (
                    "random", planner) not in self.done:
                out += [Task(RandomWorld(seed), planner=planner,
                             suite="random", runner=run_random_task)
                        for seed in range(self.random_count)]
            if "barn" in self.suites and self.barn_folder and (
                    "barn", planner) not in self.done:
                folder = os.path.abspath(self.barn_folder)
                out += [Task(BarnWorld(folder, k,
                                       reach=self.barn_reach.get(k)),
                             planner=planner, suite="barn",
                             runner=run_barn_task)
                        for k in self.barn_worlds]
            if "crossing" in self.suites and (
                    "crossing", planner) not in self.done:
                out += [crossing_task(n, k, self.rotations, planner)
                        for n in self.robot_counts
                        for k in range(self.rotations)]
        return out


def barn_reachability(folder: str, index: int) -> RunRow:
    """A row holding only BARN world ``index``'s reachability for the
    default body (computed once for every planner of a comparison); never
    raises (``error`` with the reason)."""
    from drake_adaptive.benchmarks.barn_inputs import (
        barn_error_run, load_barn_inputs)
    from drake_adaptive.benchmarks.reach_cache import reach_of
    from drake_adaptive.worlds.barn import barn_world_name
    began = time.perf_counter()
    world = barn_world_name(index)
    try:
        scenario, _ = load_barn_inputs(folder, index, None, ())
        reach = reach_of(scenario, None)
        return RunRow(
            suite="barn-reachability", world=world, planner="-",
            outcome="decided", reachable=reach.reachable,
            reachability_certain=reach.certain,
            shortest_length=reach.path_length,
            wall_time=time.perf_counter() - began)
    except (Exception, SystemExit) as e:  # noqa: BLE001 -- an error row
        return barn_error_run(world, "-", e, began)


def run_tasks(tasks: typing.Sequence, *, workers: int = None,
              scheduler: str = None, progress: bool = False,
              on_result: typing.Callable = None) -> list[RunRow]:
    """Runs ``tasks`` (of :meth:`ComparisonPlan.tasks`,
    :func:`crossing_task`, :func:`reachability_task`) on the batch engine
    (:func:`~drake_adaptive.engine.batch.run_batch`); ``on_result`` sees the
    rows of each task (a list) as it ends. Returns every row, in the order
    they ended. Ctrl-C or SIGTERM raises ``BatchInterrupted``
    (:func:`rows_of` its ``report`` for what finished)."""
    from drake_adaptive.engine.batch import run_batch
    report = run_batch(tasks, workers=workers, scheduler=scheduler,
                       progress=progress, on_result=None if on_result is None
                       else (lambda result: on_result(_flat(result))))
    return rows_of(report)


def rows_of(report) -> list[RunRow]:
    """The rows of a batch report of benchmark tasks, flat."""
    return [row for result in report.rows for row in _flat(result)]


def comparison_table(rows: typing.Sequence[RunRow]) -> list[dict]:
    """One summary per (suite, planner), suites in :data:`SUITES` order."""
    from drake_adaptive.benchmarks.crossing import crossing_summary
    groups = {}
    for row in rows:
        groups.setdefault((row.suite, row.planner), []).append(row)
    order = {s: i for i, s in enumerate(SUITES)}
    table = []
    for (suite, planner), group in sorted(
            groups.items(), key=lambda kv: (order.get(kv[0][0], 99),
                                            kv[0][1])):
        summary = summarize(group)
        summary.update(suite=suite, planner=planner)
        if suite == "crossing":
            summary.update(crossing_summary(group))
        table.append(summary)
    return table


def markdown(table: typing.Sequence[dict], *, note: str = "") -> str:
    """The table as markdown: one line per (suite, planner)."""
    header = ["suite", "planner"] + [label for _, label, _ in
                                     SUMMARY_COLUMNS] + ["crossings all "
                                                         "arrived / contact"]
    lines = ["| " + " | ".join(header) + " |",
             "|" + "---|" * len(header)]
    for s in table:
        cells = [s["suite"], f"`{s['planner']}`"] + [
            format_cell(s.get(key), fmt) for key, _, fmt in SUMMARY_COLUMNS]
        cells.append(f"{s['all_arrived']}/{s['crossings']} / "
                     f"{s['with_contact']}" if "crossings" in s else "")
        lines.append("| " + " | ".join(cells) + " |")
    return (note + "\n\n" if note else "") + "\n".join(lines) + "\n"


def write_comparison(rows, out: str, *, note: str = "") -> dict:
    """Writes comparison.md and comparison.json (summaries and every row) in
    ``out``; returns their paths (the figure is
    :func:`drake_adaptive.viz.compare.write_comparison_figure`'s)."""
    os.makedirs(out, exist_ok=True)
    table = comparison_table(rows)
    paths = {k: os.path.join(out, f"comparison.{k}")
             for k in ("md", "json")}
    with open(paths["md"], "w") as f:
        f.write(markdown(table, note=note))
    with open(paths["json"], "w") as f:
        json.dump({"note": note, "table": table,
                   "rows": [r.as_dict(BENCHMARK_COLUMNS) for r in rows]},
                  f, indent=1,
                  allow_nan=False)
    return paths

