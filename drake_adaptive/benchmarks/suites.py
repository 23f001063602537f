"""The judge's criteria the benchmarks (BARN, compare, crossing) share.

Their overrides go through :mod:`drake_adaptive.worlds.overrides`, their
runs on the batch engine (:func:`~drake_adaptive.engine.batch.run_batch`,
as :class:`~drake_adaptive.engine.tasks.Task` with a runner)."""


def suite_criteria(scenario, **changes):
    """The judge's criteria for a benchmark run of ``scenario``
    (:class:`~drake_adaptive.loop.judge.JudgeCriteria`): the robot's body
    and the judge's own goal tolerance and BARN rule. Every suite (BARN,
    random, paper, crossing, and the navground peer's runs) is judged by
    these, so that no planner parameter (``--set planner.…``) changes what
    a benchmark calls reached."""
    from drake_adaptive.loop.judge import JudgeCriteria
    return JudgeCriteria.for_robot(scenario.robot, **changes)
