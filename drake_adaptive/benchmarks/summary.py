"""One row per benchmark run and the summary every benchmark reports.

BARN, random worlds, the paper worlds, crossings and the navground peer all
report rows with the same columns, so that :mod:`drake_adaptive.benchmarks.compare`
can put them in one table. Counting rules, chosen here:

- ``success`` is ``reached`` over the runs whose world is *reachable*
  (:mod:`drake_adaptive.worlds.reachability`, the conservative grid); a run
  in an unreachable world is left out of that rate, and one that ends
  ``stuck`` or ``timeout`` there is counted as ``right_refusals`` (it did not
  pretend to arrive and did not hit anything).
- collisions, stuck, timeouts, missed, faults and errors are counted over
  all runs.
- ``mean_path_ratio`` (path length over the suite's reference),
  ``mean_shortest_ratio`` (over the grid's shortest way for the body) and
  ``mean_time_to_arrive`` are over the runs that reached.
"""

import dataclasses
import math
import os
import statistics
import time
import traceback
import typing

import numpy as np

PATH_STEP = 0.05
"""Spacing (m) of the thinned path kept for figures."""


@dataclasses.dataclass
class BenchmarkRun:
    """One run, in plain values (it crosses process boundaries)."""

    suite: str
    """``barn``, ``random``, ``paper``, ``crossing`` …"""
    world: str
    """Which world in the suite (e.g. ``barn_12``, ``seed 7``)."""
    planner: str
    outcome: str
    reason: str = ""
    sim_time: float = math.nan
    path_length: float = math.nan
    reference_length: float = math.nan
    """The suite's reference (BARN: the dataset's path; otherwise the grid
    path of :mod:`~drake_adaptive.worlds.reachability`, or the straight
    line)."""
    shortest_length: float = math.nan
    """The shortest way the body fits through (the conservative grid path
    of :mod:`~drake_adaptive.worlds.reachability`, an upper bound within
    some 8 % of the true one); nan where not computed."""
    min_clearance: float = math.nan
    reachable: typing.Optional[bool] = None
    """None: not decided (counted as reachable)."""
    reachability_certain: typing.Optional[bool] = None
    wall_time: float = math.nan
    path: list = dataclasses.field(default_factory=list)
    """The driven path, thinned ([u, v] pairs), for figures."""

    @property
    def path_ratio(self) -> float:
        """Path length over the suite's reference length."""
        if not (self.reference_length > 0.0):
            return math.nan
        return self.path_length / self.reference_length

    @property
    def shortest_ratio(self) -> float:
        """Path length over the grid's shortest way for the body."""
        if not (self.shortest_length > 0.0):
            return math.nan
        return self.path_length / self.shortest_length

    def row(self) -> dict:
        """The scalar columns, JSON-ready (nan and inf as None)."""
        out = {}
        for field in dataclasses.fields(self):
            if field.name == "path":
                continue
            out[field.name] = _plain(getattr(self, field.name))
        out["path_ratio"] = _plain(self.path_ratio)
        out["shortest_ratio"] = _plain(self.shortest_ratio)
        return out


def from_row(row: dict, path=()) -> BenchmarkRun:
    """The run of a :meth:`BenchmarkRun.row` (None read back as nan)."""
    names = {f.name for f in dataclasses.fields(BenchmarkRun)}
    values = {}
    for key, value in row.items():
        if key not in names or key == "path":
            continue
        if value is None and key not in ("reachable",
                                         "reachability_certain"):
            value = math.nan
        values[key] = value
    return BenchmarkRun(path=list(path), **values)


def _plain(value):
    if isinstance(value, float):
        return round(value, 6) if math.isfinite(value) else None
    return value


COUNTED = ("collision", "stuck", "timeout", "missed", "fault", "error")


def summarize(runs: typing.Sequence[BenchmarkRun]) -> dict:
    """The summary columns over ``runs`` (see the module docstring)."""
    reachable = [r for r in runs if r.reachable is not False]
    reached = [r for r in reachable if r.outcome == "reached"]
    arrived = [r for r in runs if r.outcome == "reached"]
    ratios = [r.path_ratio for r in arrived if math.isfinite(r.path_ratio)]
    shortest = [r.shortest_ratio for r in arrived
                if math.isfinite(r.shortest_ratio)]
    times = [r.sim_time for r in arrived if math.isfinite(r.sim_time)]
    summary = {
        "runs": len(runs),
        "reachable": len(reachable),
        "reached": len(arrived),
        "success": (len(reached) / len(reachable)) if reachable else None,
    }
    for outcome in COUNTED:
        summary[outcome] = sum(r.outcome == outcome for r in runs)
    summary["right_refusals"] = sum(
        r.reachable is False and r.outcome in ("stuck", "timeout")
        for r in runs)
    summary["uncertain_reachability"] = sum(
        r.reachability_certain is False for r in runs)
    summary["mean_path_ratio"] = statistics.fmean(ratios) if ratios else None
    summary["mean_shortest_ratio"] = statistics.fmean(shortest) if \
        shortest else None
    summary["mean_time_to_arrive"] = statistics.fmean(times) if times \
        else None
    return summary


SUMMARY_COLUMNS = (
    ("runs", "runs", "{}"), ("reachable", "reachable", "{}"),
    ("success", "success", "{:.1%}"), ("collision", "collisions", "{}"),
    ("stuck", "stuck", "{}"), ("timeout", "timeouts", "{}"),
    ("missed", "missed", "{}"), ("fault", "faults", "{}"),
    ("error", "errors", "{}"), ("mean_path_ratio", "path ratio", "{:.2f}"),
    ("mean_shortest_ratio", "path/shortest", "{:.2f}"),
    ("mean_time_to_arrive", "time to arrive (s)", "{:.0f}"))


def format_cell(value, fmt: str) -> str:
    return "-" if value is None else fmt.format(value)


def text_table(header: typing.Sequence[str],
               lines: typing.Sequence[typing.Sequence[str]]) -> str:
    """Columns padded to their widest cell."""
    lines = [tuple(header)] + [tuple(line) for line in lines]
    widths = [max(len(line[i]) for line in lines) for i in range(len(header))]
    return "\n".join("  ".join(cell.ljust(w) for cell, w in zip(line, widths))
                     .rstrip() for line in lines)


def summary_line(summary: dict) -> str:
    """The summary as one readable line."""
    return ", ".join(f"{label} {format_cell(summary[key], fmt)}"
                     for key, label, fmt in SUMMARY_COLUMNS)


def thin_path(points: np.ndarray, step: float = PATH_STEP) -> list:
    """Every point at least ``step`` past the last kept one, and the end."""
    if not len(points):
        return []
    kept = [points[0]]
    for point in points[1:]:
        if math.dist(point, kept[-1]) >= step:
            kept.append(point)
    if not np.array_equal(kept[-1], points[-1]):
        kept.append(points[-1])
    return [[round(float(u), 4), round(float(v), 4)] for u, v in kept]


def error_run(suite, world, planner, error, began) -> BenchmarkRun:
    """The row of a run that raised (a bug, never expected)."""
    last = traceback.extract_tb(error.__traceback__)[-1]
    return BenchmarkRun(
        suite=suite, world=world, planner=planner, outcome="error",
        reason=(f"{type(error).__name__}: {error} "
                f"({os.path.basename(last.filename)}:{last.lineno})"),
        wall_time=time.perf_counter() - began)
