"""The planner and parameter choices the benchmarks (BARN, compare,
crossing) share. Their runs go on the batch engine
(:func:`~drake_adaptive.engine.batch.run_batch`, as
:class:`~drake_adaptive.engine.tasks.CallTask`)."""

# The one overrides parser (typed, on a copy, ``--set`` strings or
# (field, value) pairs), re-exported for the benchmarks.
from drake_adaptive.worlds.overrides import apply_overrides  # noqa: F401

from drake_adaptive.planners import planner_names


def set_planner(scenario, kind: str) -> None:
    """Selects planner ``kind`` for ``scenario`` (its ``planner_kind``)."""
    kinds = planner_names()
    if kind not in kinds:
        raise ValueError(f"unknown planner {kind!r}; known: "
                         f"{', '.join(kinds)}")
    if hasattr(scenario, "planner_kind"):
        scenario.planner_kind = kind
    elif kind != "paper":
        raise ValueError(f"planner {kind!r}: this installation has no "
                         "planner_kind scenario key")


def suite_criteria(scenario, **changes):
    """The judge's criteria for a benchmark run of ``scenario``
    (:class:`~drake_adaptive.loop.judge.JudgeCriteria`): the robot's body
    and the judge's own goal tolerance and BARN rule. Every suite (BARN,
    random, paper, crossing, and the navground peer's runs) is judged by
    these, so that no planner parameter (``--set planner.…``) changes what
    a benchmark calls reached."""
    from drake_adaptive.loop.judge import JudgeCriteria
    return JudgeCriteria.for_robot(scenario.robot, **changes)
