"""A run's modes as phases, and the lettered switches between them.

While wrapping a corner the planner often flickers for one to five ticks
(0.1-0.5 s) between avoidance, self-rotation and tracking. The paper's
letters mark the changes a reader sees in the path, not these blips, so the
letters here mark switches between phases of at least ``min_duration``
(default :data:`MIN_PHASE` = 2 s) after shorter ones are merged into their
neighbours (:func:`sustained_phases`).

**Letters are per run.** Each run's switches are lettered a, b, c, ... in
its own order and named with the start: ``S2 a`` is the first switch of the
run from start S2 (``start_index`` 1). So a switch has the same name in the
trajectory figure, the time series, a figure of that start alone
(``--start 2``) and one of all starts. (The paper letters Fig. 8's two
starts a, b then c; ``docs/visualization.md`` and the figure itself map
ours to the paper's.)
"""

import dataclasses
import string
import typing

import numpy as np

from drake_adaptive.mode import Mode
from drake_adaptive.viz.style import AVOIDANCE, SELF_ROTATION, TRACKING

MIN_PHASE = 2.0
"""Shortest phase (s) whose start gets a letter; see the module docstring.
At the planner's pace (d_n/Δt = 0.04 m/s) 2 s is 0.08 m of path, under half
the robot's radius: a shorter phase is not a stretch one can see in a figure
of a 6 m world."""


def start_label(start_index: int) -> str:
    """The name of a start everywhere a person reads it (figures, file
    names, the CLI's ``--start``): S1 for ``start_index`` 0. Python's
    ``start_index`` stays 0-based, as any Python index."""
    return f"S{int(start_index) + 1}"


def phase_kind(mode) -> str:
    """The kind a mode is drawn as. Both self-rotation senses are one kind;
    the one ``GOAL_REACHED`` tick at the end belongs to the tracking that
    brought the robot there."""
    mode = Mode(int(mode))
    if mode.is_self_rotation:
        return SELF_ROTATION
    if mode == Mode.OBSTACLE_AVOIDANCE:
        return AVOIDANCE
    return TRACKING


@dataclasses.dataclass
class Phase:
    """A stretch of samples ``[first, stop)`` drawn as one kind."""

    kind: str
    first: int
    stop: int
    t_start: float
    t_end: float

    @property
    def duration(self) -> float:
        return self.t_end - self.t_start


def runs_of(kinds: typing.Sequence) -> list[list]:
    """[kind, first, stop] of each maximal run of equal values."""
    runs = []
    for k, kind in enumerate(kinds):
        if runs and runs[-1][0] == kind:
            runs[-1][2] = k + 1
        else:
            runs.append([kind, k, k + 1])
    return runs


def sustained_phases(times, modes, *, min_duration: float = MIN_PHASE,
                     period: float = None) -> list[Phase]:
    """The run as phases of at least ``min_duration`` seconds.

    Sample k counts for ``period`` seconds (default: the spacing of
    ``times``). The shortest phase under ``min_duration`` is merged into its
    neighbours, again and again: into both when they are of one kind (a blip
    inside a phase), else into the longer one. Merging shortest first keeps
    a sustained phase that is broken by a few blips whole, rather than
    letting the blips eat it."""
    times = np.asarray(times, dtype=float)
    if not len(times):
        return []
    if period is None:
        period = float(np.median(np.diff(times))) if len(times) > 1 else 0.1
    runs = runs_of([phase_kind(m) for m in modes])

    def duration(run):
        return (run[2] - run[1]) * period

    while len(runs) > 1:
        k = min(range(len(runs)), key=lambda i: (duration(runs[i]), i))
        if duration(runs[k]) >= min_duration - 1e-6 * period:
            break  # (the tolerance absorbs the rounding of the period)
        left = runs[k - 1] if k > 0 else None
        right = runs[k + 1] if k + 1 < len(runs) else None
        if left and right and left[0] == right[0]:
            left[2] = right[2]
            del runs[k:k + 2]
        elif right is None or (left and duration(left) >= duration(right)):
            left[2] = runs[k][2]
            del runs[k]
        else:
            right[1] = runs[k][1]
            del runs[k]
    # Sample k's mode drove the robot from times[k-1] to times[k].
    return [Phase(kind, first, stop, float(times[max(first - 1, 0)]),
                  float(times[stop - 1]))
            for kind, first, stop in runs]


@dataclasses.dataclass
class SwitchPoint:
    """Where a run passes from one sustained phase to the next."""

    letter: str
    """a, b, c, ... in the order of this run's switches."""
    start_index: int
    sample: int
    """Index of the pose where the old phase ended (the new phase's first
    mode drives the robot away from it)."""
    time: float
    before: str
    after: str

    @property
    def label(self) -> str:
        """The switch's name in every view: ``S2 a``."""
        return f"{start_label(self.start_index)} {self.letter}"


def letters():
    """a, b, ..., z, aa, ab, ..."""
    for n in range(1, 4):
        for k in range(26 ** n):
            text, m = "", k
            for _ in range(n):
                text = string.ascii_lowercase[m % 26] + text
                m //= 26
            yield text


def run_switches(result, *, min_duration: float = MIN_PHASE
                 ) -> tuple[list[Phase], list[SwitchPoint]]:
    """Phases of one run and its switches, lettered a, b, c, ... from the
    run alone (so the same in every view of it)."""
    phases = sustained_phases(result.times, result.modes,
                              min_duration=min_duration)
    names = letters()
    points = []
    for before, after in zip(phases, phases[1:]):
        sample = max(after.first - 1, 0)
        points.append(SwitchPoint(
            letter=next(names), start_index=int(result.start_index),
            sample=sample, time=float(result.times[sample]),
            before=before.kind, after=after.kind))
    return phases, points


def switch_points(results, *, min_duration: float = MIN_PHASE
                  ) -> tuple[list[list[Phase]], list[SwitchPoint]]:
    """:func:`run_switches` of each result: the phases of each, and every
    switch (each run lettered on its own)."""
    all_phases, points = [], []
    for result in results:
        phases, run_points = run_switches(result, min_duration=min_duration)
        all_phases.append(phases)
        points += run_points
    return all_phases, points
