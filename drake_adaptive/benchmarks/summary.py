"""A benchmark run's row and the summary every benchmark reports.

BARN, random worlds, the paper worlds, crossings and the navground peer all
report :class:`~drake_adaptive.loop.rows.RunRow` rows (written in its
:data:`~drake_adaptive.loop.rows.BENCHMARK_COLUMNS` view), so that
:mod:`drake_adaptive.benchmarks.compare` can put them in one table.
Counting rules, chosen here:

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
  ``mean_barn_score_2ms``: the challenge's score
  (:func:`~drake_adaptive.loop.rows.barn_score`) at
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

import os
import statistics
import time
import traceback
import typing

from drake_adaptive.loop.rows import RunRow, known


COUNTED = ("collision", "stuck", "timeout", "missed", "fault", "error")


def _mean(values):
    values = [v for v in values if known(v)]
    return statistics.fmean(values) if values else None


def summarize(runs: typing.Sequence[RunRow]) -> dict:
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


def short_summary(summary: dict, *, barn: bool = False) -> str:
    """The summary in at most about 70 columns, for a terminal's line
    (every number is in the table files): reached over the worlds not
    proved unreachable, the failures by kind, the path over the shortest
    way and the time to arrive; with ``barn``, BARN's own success and
    score."""
    def cell(key, fmt):
        return format_cell(summary.get(key), fmt)
    # The failures by kind, those that happened (every count is in the
    # files, zeros included).
    failed = ", ".join(f"{label} {summary[key]}" for key, label in (
        ("collision", "coll"), ("stuck", "stuck"), ("timeout", "timeout"),
        ("missed", "missed"), ("fault", "fault"), ("error", "error"))
        if summary.get(key))
    text = (f"{summary.get('reached', '-')}/{summary.get('reachable', '-')}"
            f" = {cell('success', '{:.1%}')}" + (f", {failed}" if failed
                                                 else "")
            + f"; path {cell('mean_shortest_ratio', '{:.2f}')}, "
            f"{cell('mean_time_to_arrive', '{:.1f}')} s")
    if barn:
        text += (f"; BARN {cell('barn_success', '{:.1%}')}, score "
                 f"{cell('mean_barn_score', '{:.3f}')}")
    return text


def error_run(suite, world, planner, error, began) -> RunRow:
    """The row of a run that raised (a bug, never expected)."""
    last = traceback.extract_tb(error.__traceback__)[-1]
    return RunRow.error(
        f"{type(error).__name__}: {error} "
        f"({os.path.basename(last.filename)}:{last.lineno})",
        suite=suite, world=world, planner=planner,
        wall_time=time.perf_counter() - began)


def from_result(result, *, suite: str, world: str, planner: str,
                v_max: float, reference_length: float, began: float,
                reach=None, reachable=None, certain=None) -> RunRow:
    """The benchmark row of a
    :class:`~drake_adaptive.loop.simulate.SimulationResult` (ours or a
    peer's), its thinned path kept: ``reach`` a :class:`Reachability` (or
    None, then ``reachable``/``certain`` as given), ``began`` the run's
    ``time.perf_counter()`` at its start (the row's wall time is the
    task's)."""
    if reach is not None:
        reachable, certain = reach.reachable, reach.certain
    return result.row(
        path=True, suite=suite, world=world, planner=planner,
        reference_length=reference_length,
        shortest_length=None if reach is None else reach.path_length,
        reachable=reachable, reachability_certain=certain,
        wall_time=time.perf_counter() - began,
        barn_success=bool(result.barn_success), v_max=float(v_max))
