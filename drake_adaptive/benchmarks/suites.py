"""The planner and parameter choices the benchmarks (BARN, compare,
crossing) share. Their runs go on the batch engine
(:func:`~drake_adaptive.engine.batch.run_batch`, as
:class:`~drake_adaptive.engine.tasks.CallTask`)."""

import typing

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


def _parse_value(text: str):
    lowered = text.strip().lower()
    if lowered in ("true", "false"):
        return lowered == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def apply_overrides(scenario, overrides: typing.Sequence[str]) -> None:
    """Applies ``field.sub=value`` settings (e.g. ``planner.d_s=0.12``) to
    ``scenario``; raises ``ValueError`` naming an unknown field."""
    for item in overrides:
        name, sep, value = item.partition("=")
        if not sep or not name:
            raise ValueError(f"--set {item!r}: expected FIELD=VALUE, e.g. "
                             "planner.d_s=0.12")
        target = scenario
        parts = name.split(".")
        for part in parts[:-1]:
            if not hasattr(target, part):
                raise ValueError(f"--set {item!r}: no field {name!r}")
            target = getattr(target, part)
        if not hasattr(target, parts[-1]) or parts[-1].startswith("_"):
            raise ValueError(f"--set {item!r}: no field {name!r}")
        old = getattr(target, parts[-1])
        new = _parse_value(value)
        if isinstance(old, float) and isinstance(new, int) and not \
                isinstance(new, bool):
            new = float(new)
        if type(new) is not type(old):
            raise ValueError(f"--set {item!r}: {name} takes a "
                             f"{type(old).__name__}")
        setattr(target, parts[-1], new)


def suite_criteria(scenario, **changes):
    """The judge's criteria for a benchmark run of ``scenario``
    (:class:`~drake_adaptive.loop.judge.JudgeCriteria`): the robot's body
    and the judge's own goal tolerance and BARN rule. Every suite (BARN,
    random, paper, crossing, and the navground peer's runs) is judged by
    these, so that no planner parameter (``--set planner.…``) changes what
    a benchmark calls reached."""
    from drake_adaptive.loop.judge import JudgeCriteria
    return JudgeCriteria.for_robot(scenario.robot, **changes)
