"""What a BARN run reads from its folder (the world, with ``--set``, and
the reference length), and the row of a run that could not: shared by our
planners' runs (:mod:`~drake_adaptive.benchmarks.barn`) and the navground
peer's (:mod:`~drake_adaptive.benchmarks.peers`)."""

import time
import typing

from drake_adaptive.benchmarks.summary import error_run
from drake_adaptive.loop.rows import RunRow
from drake_adaptive.worlds.overrides import apply_overrides
# The reason's prefix of a row whose world or path file could not be read
# (the batch then ends with exit status 2): the engine's, one for all.
from drake_adaptive.engine.tasks import BAD_INPUT


def load_barn_inputs(folder, index, body_radius, overrides):
    """(scenario with ``overrides``, reference length) of world ``index``;
    a file that cannot be used raises ``ValueError`` starting with
    :data:`BAD_INPUT`."""
    from drake_adaptive.worlds.barn import (
        load_barn_scenario, reference_path_length)
    try:
        scenario = load_barn_scenario(folder, index, body_radius=body_radius)
        return (apply_overrides(scenario, overrides),
                reference_path_length(folder, index))
    except ValueError as e:
        raise ValueError(BAD_INPUT + " ".join(str(e).split())) from None


def barn_error_run(world, planner, e, began) -> RunRow:
    """The ``error`` row of a world whose run raised: its reason is the
    one line of :func:`load_barn_inputs` for a file that cannot be used
    (bad input), else the exception and where it was raised."""
    if isinstance(e, ValueError) and str(e).startswith(BAD_INPUT):
        return RunRow.error(str(e), suite="barn", world=world,
                            planner=planner,
                            wall_time=time.perf_counter() - began)
    return error_run("barn", world, planner, e, began)


def barn_run(folder, index: int, planner: str, run: typing.Callable, *,
             body_radius: float = None, overrides: typing.Sequence = (),
             check_reachability: bool = True,
             reach: dict = None) -> RunRow:
    """The row of BARN world ``index``, for our planners and the peer
    alike: its inputs read (:func:`load_barn_inputs`), its reachability
    for the body decided (or ``reach``, known already), then
    ``run(scenario, world=, reference=, reach=, began=)`` gives the row;
    a run that raises is an ``error`` row (:func:`barn_error_run`)."""
    from drake_adaptive.benchmarks.reach_cache import reach_of
    from drake_adaptive.worlds.barn import barn_world_name
    began = time.perf_counter()
    world = barn_world_name(index)
    try:
        scenario, reference = load_barn_inputs(folder, index, body_radius,
                                               overrides)
        reach = reach_of(scenario, reach, check_reachability)
        return run(scenario, world=world, reference=reference, reach=reach,
                   began=began)
    # pydrake raises a failed internal check as SystemExit: record it too.
    except (Exception, SystemExit) as e:  # noqa: BLE001 -- an error row
        return barn_error_run(world, planner, e, began)
