"""One row per benchmark run and the summary every benchmark reports.

BARN, random worlds, the paper worlds, crossings and the navground peer all
report rows with the same columns, so that :mod:`drake_adaptive.benchmarks.compare`
can put them in one table. Counting rules, chosen here:

- ``success`` is ``reached`` over the runs of the *denominator*: every
  run except those in a world *proved* unreachable for the body
  (:mod:`drake_adaptive.worlds.reachability`: ``reachable`` False and
  ``reachability_certain`` True). A world whose reachability is undecided
  (not computed, or the two grids disagree) stays in, and a run there that
  did not reach counts as a failure. A run in a proved-unreachable world
  that ends ``stuck`` or ``timeout`` is counted as ``right_refusals`` (it
  did not pretend to arrive and did not hit anything).
- ``barn_success``: BARN's own rule (within 1 m of the goal, no collision
  before, within its 100 s; :class:`~drake_adaptive.loop.judge.JudgeCriteria`)
  over the same denominator. ``mean_barn_score`` and
  ``mean_barn_score_2ms``: the challenge's score (:func:`barn_score`) at
  the robot's own v_max and at the challenge's 2 m/s, averaged over the
  denominator (a failure scores 0).
- collisions, stuck, timeouts, missed, faults and errors are counted over
  all runs.
- ``mean_path_ratio`` (path length over the suite's reference),
  ``mean_shortest_ratio`` (over the grid's shortest way for the body) and
  ``mean_time_to_arrive`` are over the runs that reached.
- ``mean_dv``: wheel smoothness, the mean |Δv| (m/s per tick) of the
  applied wheel speeds over both wheels, averaged over the runs.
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

BARN_SPEED = 2.0
"""m/s: the speed the BARN challenge's optimal time is taken at."""


def barn_score(success, time: float, reference_length: float,
               speed: float) -> float:
    """The BARN challenge's score of one run: 1_success · T_opt /
    clip(T, 2 T_opt, 8 T_opt), T_opt = ``reference_length`` / ``speed``
    (the dataset's path at that speed) and T the run's ``time`` to BARN's
    arrival (s). 0 for a failure; nan when T_opt is unknown or success
    was not judged (None)."""
    if success is None or not (reference_length > 0.0 and speed > 0.0):
        return math.nan
    if not success:
        return 0.0
    optimal = reference_length / speed
    return optimal / min(max(time, 2.0 * optimal), 8.0 * optimal)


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
    barn_success: typing.Optional[bool] = None
    """BARN's own success rule (JudgeCriteria: within 1 m of the goal, no
    collision before, within 100 s); None: not judged (an older row)."""
    barn_time: float = math.nan
    """BARN's time to arrive (s, within 1 m); nan if it never did."""
    v_max: float = math.nan
    """The robot's wheel speed bound (m/s): BARN's score at its own
    speed."""
    mean_dv: float = math.nan
    """Wheel smoothness: mean |Δv| (m/s per tick) over both applied wheel
    speeds (:func:`~drake_adaptive.loop.simulate.mean_dv`)."""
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

    @property
    def barn_score(self) -> float:
        """BARN's score with T_opt at the robot's own v_max."""
        return barn_score(self.barn_success, self.barn_time,
                          self.reference_length, self.v_max)

    @property
    def barn_score_2ms(self) -> float:
        """BARN's score with T_opt at the challenge's 2 m/s."""
        return barn_score(self.barn_success, self.barn_time,
                          self.reference_length, BARN_SPEED)

    @property
    def decided_unreachable(self) -> bool:
        """The world is proved unreachable for the body: the one reason a
        run leaves the success denominator."""
        return self.reachable is False and self.reachability_certain is True

    def row(self) -> dict:
        """The scalar columns, JSON-ready (nan and inf as None)."""
        out = {}
        for field in dataclasses.fields(self):
            if field.name == "path":
                continue
            out[field.name] = _plain(getattr(self, field.name))
        for name in ("path_ratio", "shortest_ratio", "barn_score",
                     "barn_score_2ms"):
            out[name] = _plain(getattr(self, name))
        return out


def from_row(row: dict, path=()) -> BenchmarkRun:
    """The run of a :meth:`BenchmarkRun.row` (None read back as nan)."""
    names = {f.name for f in dataclasses.fields(BenchmarkRun)}
    values = {}
    for key, value in row.items():
        if key not in names or key == "path":
            continue
        if value is None and key not in ("reachable", "reachability_certain",
                                         "barn_success"):
            value = math.nan
        values[key] = value
    return BenchmarkRun(path=list(path), **values)


def _plain(value):
    if isinstance(value, float):
        return round(value, 6) if math.isfinite(value) else None
    return value


COUNTED = ("collision", "stuck", "timeout", "missed", "fault", "error")


def _mean(values):
    values = [v for v in values if math.isfinite(v)]
    return statistics.fmean(values) if values else None


def summarize(runs: typing.Sequence[BenchmarkRun]) -> dict:
    """The summary columns over ``runs`` (see the module docstring)."""
    counted = [r for r in runs if not r.decided_unreachable]
    reached = [r for r in counted if r.outcome == "reached"]
    arrived = [r for r in runs if r.outcome == "reached"]
    judged_barn = [r for r in counted if r.barn_success is not None]
    summary = {
        "runs": len(runs),
        "reachable": len(counted),
        "reached": len(arrived),
        "success": (len(reached) / len(counted)) if counted else None,
        "barn_success": (sum(bool(r.barn_success) for r in judged_barn)
                         / len(judged_barn)) if judged_barn else None,
    }
    for outcome in COUNTED:
        summary[outcome] = sum(r.outcome == outcome for r in runs)
    summary["right_refusals"] = sum(
        r.decided_unreachable and r.outcome in ("stuck", "timeout")
        for r in runs)
    summary["uncertain_reachability"] = sum(
        r.reachable is None or r.reachability_certain is False
        for r in runs)
    summary["mean_path_ratio"] = _mean(r.path_ratio for r in arrived)
    summary["mean_shortest_ratio"] = _mean(r.shortest_ratio
                                           for r in arrived)
    summary["mean_time_to_arrive"] = _mean(r.sim_time for r in arrived)
    summary["mean_barn_score"] = _mean(r.barn_score for r in counted)
    summary["mean_barn_score_2ms"] = _mean(r.barn_score_2ms
                                           for r in counted)
    summary["mean_dv"] = _mean(r.mean_dv for r in runs)
    return summary


SUMMARY_COLUMNS = (
    ("runs", "runs", "{}"), ("reachable", "reachable", "{}"),
    ("success", "success", "{:.1%}"), ("collision", "collisions", "{}"),
    ("stuck", "stuck", "{}"), ("timeout", "timeouts", "{}"),
    ("missed", "missed", "{}"), ("fault", "faults", "{}"),
    ("error", "errors", "{}"), ("mean_path_ratio", "path ratio", "{:.2f}"),
    ("mean_shortest_ratio", "path/shortest", "{:.2f}"),
    ("mean_time_to_arrive", "time to arrive (s)", "{:.1f}"),
    ("barn_success", "BARN success (1 m)", "{:.1%}"),
    ("mean_barn_score", "BARN score (v_max)", "{:.3f}"),
    ("mean_barn_score_2ms", "BARN score (2 m/s)", "{:.3f}"),
    ("mean_dv", "mean_dv (m/s/tick)", "{:.4f}"))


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


def from_result(result, *, suite: str, world: str, planner: str,
                v_max: float, reference_length: float, began: float,
                reach=None, reachable=None, certain=None) -> BenchmarkRun:
    """The row of a :class:`~drake_adaptive.loop.simulate.SimulationResult`
    (ours or a peer's): ``reach`` a :class:`Reachability` (or None, then
    ``reachable``/``certain`` as given), ``began`` the run's
    ``time.perf_counter()`` at its start."""
    if reach is not None:
        reachable, certain = reach.reachable, reach.certain
    return BenchmarkRun(
        suite=suite, world=world, planner=planner, outcome=result.outcome,
        reason=result.reason, sim_time=result.sim_time,
        path_length=result.path_length, reference_length=reference_length,
        shortest_length=math.nan if reach is None else reach.path_length,
        min_clearance=result.min_clearance, reachable=reachable,
        reachability_certain=certain,
        wall_time=time.perf_counter() - began,
        barn_success=bool(result.barn_success),
        barn_time=math.nan if result.barn_time is None else result.barn_time,
        v_max=float(v_max), mean_dv=result.mean_dv,
        path=thin_path(result.poses[:, :2]))
