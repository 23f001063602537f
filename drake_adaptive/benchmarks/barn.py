"""The BARN benchmark: every chosen world of a BARN folder, one run each,
judged like every other run here, with the dataset's reference path and the
world's reachability for the robot body."""

import os
import typing

from drake_adaptive.benchmarks.summary import from_result
from drake_adaptive.loop.rows import RunRow
from drake_adaptive.benchmarks.barn_inputs import barn_run
from drake_adaptive.benchmarks.suites import suite_criteria
from drake_adaptive.engine.tasks import BarnWorld, Task, with_planner


def run_barn_world(folder: str, index: int, planner: str = "paper",
                   body_radius: float = None,
                   overrides: typing.Sequence[str] = (),
                   check_reachability: bool = True,
                   reach: dict = None, robot: str = "kinematic") -> RunRow:
    """Simulates BARN world ``index`` of ``folder``; never raises (a run
    that does is an ``error`` row). ``reach``: the world's reachability
    for this body, known already (:mod:`~drake_adaptive.benchmarks.
    reach_cache`), not computed again. ``robot``: ``simulate``'s
    (``multibody``: the shipped SDFormat robot among the world's
    cylinders as plant geometry, ``worlds/multibody.py``)."""
    from drake_adaptive.loop.simulate import simulate

    def run(scenario, *, world, reference, reach, began):
        scenario = with_planner(scenario, planner)
        result = simulate(scenario, criteria=suite_criteria(scenario),
                          robot=robot)
        return from_result(result, suite="barn", world=world,
                           planner=planner, v_max=scenario.robot.v_max,
                           reference_length=reference, began=began,
                           reach=reach)
    return barn_run(folder, index, planner, run, body_radius=body_radius,
                    overrides=overrides,
                    check_reachability=check_reachability, reach=reach)


def missing_worlds(folder: str, indices: typing.Sequence[int]) -> list[int]:
    """The indices whose world or path file is not in ``folder`` (one that
    is there but not a regular file is the run's bad input, named by the
    reader)."""
    from drake_adaptive.worlds.barn import path_file, world_path
    return [k for k in indices if not (
        os.path.lexists(world_path(folder, k))
        and os.path.lexists(path_file(folder, k)))]


def run_barn_task(task) -> RunRow:
    """The runner of a BARN task (:func:`barn_tasks`): the row of
    :func:`run_barn_world`, or of the navground peer's
    :func:`~drake_adaptive.benchmarks.peers.run_barn_peer`."""
    from drake_adaptive.benchmarks.peers import is_peer, run_barn_peer
    world = task.world
    if is_peer(task.planner):
        return run_barn_peer(world.folder, world.index, task.planner,
                             world.body_radius, task.overrides, True,
                             world.reach)
    return run_barn_world(world.folder, world.index, task.planner,
                          world.body_radius, task.overrides, True,
                          world.reach, robot=world.robot)


def barn_tasks(folder: str, indices: typing.Sequence[int], *,
               planner: str = "paper", body_radius: float = None,
               overrides: typing.Sequence = (),
               reach: dict = None, robot: str = "kinematic") -> list[Task]:
    """One batch-engine task per world. The per-world extras that are not
    simulation (reference length, reachability and its shortest way) are
    computed in the task itself, on the worker, beside the run: they cost
    as much as a short run, and so spread over the workers with it;
    ``reach`` maps an index to its reachability known already (not
    computed again); ``robot`` the robot that drives
    (:func:`run_barn_world`)."""
    folder = os.path.abspath(os.fspath(folder))
    return [Task(BarnWorld(folder, int(k), body_radius,
                           reach=(reach or {}).get(int(k)), robot=robot),
                 overrides, planner, suite="barn", runner=run_barn_task)
            for k in indices]


def by_index(runs: typing.Iterable[RunRow]) -> list[RunRow]:
    """``runs`` in world-index order (the engine yields them as they end)."""
    return sorted(runs, key=lambda r: int(r.world.split("_")[1]))


def run_barn(folder: str, indices: typing.Sequence[int], *,
             planner: str = "paper", body_radius: float = None,
             overrides: typing.Sequence[str] = (), workers: int = None,
             scheduler: str = None, progress: bool = False,
             on_result: typing.Callable[[RunRow], None] = None,
             reach: dict = None, robot: str = "kinematic") -> list[RunRow]:
    """Runs every world of ``indices`` with ``planner`` (a planner kind, or
    a navground peer of :mod:`~drake_adaptive.benchmarks.peers`) on the batch
    engine (:func:`~drake_adaptive.engine.batch.run_batch`: ``workers``
    local processes, 1 in this process, or the cluster at ``scheduler``);
    ``on_result`` sees each row as it ends. Returns the rows in index
    order. Ctrl-C or SIGTERM raises the engine's ``BatchInterrupted``,
    whose ``report.rows`` are the rows that finished. ``robot``: as
    :func:`run_barn_world`'s."""
    from drake_adaptive.engine.batch import run_batch
    tasks = barn_tasks(folder, indices, planner=planner,
                       body_radius=body_radius, overrides=overrides,
                       reach=reach, robot=robot)
    report = run_batch(tasks, workers=workers, scheduler=scheduler,
                       progress=progress, on_result=on_result)
    return by_index(report.rows)
