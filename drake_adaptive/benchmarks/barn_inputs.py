"""What a BARN run reads from its folder (the world, with ``--set``, and
the reference length), and the row of a run that could not: shared by our
planners' runs (:mod:`~drake_adaptive.benchmarks.barn`) and the navground
peer's (:mod:`~drake_adaptive.benchmarks.peers`)."""

import time

from drake_adaptive.benchmarks.summary import BenchmarkRun, error_run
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


def barn_error_run(world, planner, e, began) -> BenchmarkRun:
    """The ``error`` row of a world whose run raised: its reason is the
    one line of :func:`load_barn_inputs` for a file that cannot be used
    (bad input), else the exception and where it was raised."""
    if isinstance(e, ValueError) and str(e).startswith(BAD_INPUT):
        return BenchmarkRun(suite="barn", world=world, planner=planner,
                            outcome="error", reason=str(e),
                            wall_time=time.perf_counter() - began)
    return error_run("barn", world, planner, e, began)
