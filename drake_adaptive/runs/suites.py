"""Where the benchmark runs (BARN, compare, crossing) execute, and the
planner and parameter choices they share: one small function between the
benchmarks and the engine, so that the engine can change without them.

``run_calls(function, calls, workers=...)`` calls ``function(*args)`` for
every ``args`` in ``calls``, in worker processes (threads would share one
interpreter lock), and yields the results as they end, in the order they
end. Each function must never raise (return an error row instead) and take
and return plain picklable values.
"""

import multiprocessing
import os
import typing


def planner_kinds() -> list[str]:
    """The planner names known to this installation (the registry's, or
    just ``paper`` where there is no registry)."""
    try:
        from drake_adaptive.planners import planner_names
    except ImportError:
        return ["paper"]
    return list(planner_names())


def set_planner(scenario, kind: str) -> None:
    """Selects planner ``kind`` for ``scenario`` (its ``planner_kind``)."""
    kinds = planner_kinds()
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


def run_calls(function: typing.Callable, calls: typing.Sequence[tuple], *,
              workers: int = None) -> typing.Iterator:
    """Yields ``function(*args)`` for each ``args`` in ``calls``, as they
    end, on ``workers`` processes (default: all cores; 1: in this
    process)."""
    workers = max(1, min(workers or os.cpu_count() or 1, len(calls) or 1))
    if workers == 1:
        for args in calls:
            yield function(*args)
        return
    # spawn: fresh interpreters, not forks of one with Drake loaded.
    context = multiprocessing.get_context("spawn")
    with context.Pool(workers) as pool:
        yield from pool.imap_unordered(_Star(function), calls, chunksize=1)


class _Star:
    """Picklable ``lambda args: function(*args)``."""

    def __init__(self, function):
        self.function = function

    def __call__(self, args):
        return self.function(*args)
