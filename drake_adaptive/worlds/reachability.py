"""Is the object reachable at all for the robot's body?

A benchmark that counts ``stuck`` as a failure must know whether any path
exists: in a world whose gaps are all narrower than the body, ``stuck`` is
the right answer. This module decides it on a fine grid of the plane (the
configuration space of a disk robot is the plane minus the obstacles grown
by the body radius), bracketing the exact answer from both sides:

- **conservative** (``reachable``): a cell is free when its centre is at
  least ``body_radius + h/√2`` from every obstacle (h: the grid step);
  8-connected. The straight segment between two neighbouring centres stays
  within h/√2 of one of them, so the polyline through free cells keeps the
  whole body clear: True here is a proof that a collision-free path exists.
- **optimistic**: a cell is free when its centre is at least
  ``body_radius - h/√2`` from every obstacle; 4-connected. Any
  collision-free path crosses a 4-connected chain of cells, each centre
  within h/√2 of the path, so False here is a proof that none exists.

The two agree unless some passage is close to the body's width: a door
of width w is proved passable once some cell centre (at most h/2 off its
middle line) clears it, w ≥ 2R + (1 + √2) h, and proved impassable once
w < 2R - √2 h. Where they disagree (``certain`` False) the grid is refined
(h halved, at most ``refine`` times), so the band ends up at most
3.8 h / 2^refine wide: 1.2 mm at the default h = 5 mm and refine = 2.
``reachable`` (the conservative answer) is what benchmarks count: a world
is called reachable only when a path is proved.

Bounds: the plane is unbounded, so the grid covers the obstacles, the start
and the goal with a margin of one body diameter and a few cells; past the
obstacles everything is free, so a way round the outside is on the grid.
Worlds that wall themselves in (BARN, walls given as obstacles) are bounded
by their own walls.

``path_length`` is the length of the shortest 8-connected grid path in the
conservative free space (Dijkstra, steps h and h√2): a proof-carrying
upper bound on the shortest collision-free path, within about 8 % of the
true shortest path at this clearance (the 8-connected metric's excess).
"""

import dataclasses
import math

import numpy as np

from drake_adaptive.geometry.grid import (
    clearance_to_obstacles, connected4, shortest_length)
from drake_adaptive.geometry.obstacles import ObstacleField
from drake_adaptive.params import JUDGE_GOAL_TOLERANCE
from drake_adaptive.worlds.scenario import Scenario

RESOLUTION = 0.005
"""Default grid step h (m): 5 mm. BARN's cylinder gaps come in steps of
a few cm (centres on a 0.15 m lattice), so a band of 1.2 mm after
refinement decides every one of the even half (see ``certain``)."""

REFINE = 2
"""Default number of grid refinements where the two grids disagree."""


@dataclasses.dataclass
class Reachability:
    """The answer of :func:`reachability` for one start."""

    reachable: bool
    """A collision-free path for the body is proved to exist (conservative
    grid)."""
    optimistic: bool
    """False proves that no collision-free path exists."""
    resolution: float
    """Grid step h (m)."""
    path_length: float
    """Shortest conservative grid path (m); ``nan`` when not reachable."""

    @property
    def certain(self) -> bool:
        """Both grids agree, so the answer is exact."""
        return self.reachable == self.optimistic


def _cells_near(point, radius, u0, v0, shape, resolution):
    """Indices of the cells whose centres lie within ``radius`` of
    ``point`` (at least the cell holding it)."""
    ci = int(math.floor((point[0] - u0) / resolution))
    cj = int(math.floor((point[1] - v0) / resolution))
    span = int(math.ceil(radius / resolution)) + 1
    ii, jj = [], []
    for i in range(ci - span, ci + span + 1):
        for j in range(cj - span, cj + span + 1):
            if not (0 <= i < shape[0] and 0 <= j < shape[1]):
                continue
            du = u0 + (i + 0.5) * resolution - point[0]
            dv = v0 + (j + 0.5) * resolution - point[1]
            if (i, j) == (ci, cj) or math.hypot(du, dv) <= radius:
                ii.append(i)
                jj.append(j)
    return np.array(ii, dtype=np.int64), np.array(jj, dtype=np.int64)


def reachability(scenario: Scenario, start_index: int = 0, *,
                 criteria=None, resolution: float = RESOLUTION,
                 refine: int = REFINE) -> Reachability:
    """Whether the robot body can get from start ``start_index`` to within
    the judge's goal tolerance of the object without touching an obstacle;
    see the module docstring for the two grids, the refinement and the
    bounds.

    ``criteria``: the judge's
    (:class:`~drake_adaptive.loop.judge.JudgeCriteria`, or anything with
    its ``body_radius`` and ``goal_tolerance``), default the suites' for
    the scenario's robot
    (the robot's body and :data:`~drake_adaptive.params.JUDGE_GOAL_TOLERANCE`,
    as ``benchmarks.suites.suite_criteria`` gives). Choice:
    the tolerance is the judge's, never ``scenario.planner.goal_tolerance``:
    reachability is the denominator of a benchmark's success, so a planner
    parameter must not be able to turn a failure into a right refusal."""
    if not resolution > 0.0:
        raise ValueError(f"resolution {resolution!r}: must be positive")
    if criteria is None:
        # What suite_criteria(scenario) gives: the robot's body, the
        # judge's tolerance.
        radius = float(scenario.robot.body_radius)
        tolerance = JUDGE_GOAL_TOLERANCE
    else:
        radius = float(criteria.body_radius)
        tolerance = float(criteria.goal_tolerance)
    answer = _on_grid(scenario, start_index, resolution, radius, tolerance)
    for _ in range(max(0, int(refine))):
        if answer.certain:
            break
        resolution /= 2.0
        answer = _on_grid(scenario, start_index, resolution, radius,
                          tolerance)
    return answer


def _on_grid(scenario, start_index, resolution, radius, goal_tolerance):
    start = scenario.starts[start_index]
    goal = scenario.goal
    slack = resolution / math.sqrt(2.0)
    points = [start[:2], goal]
    field = ObstacleField(scenario.obstacles)
    if not field.empty:
        u_lo, v_lo, u_hi, v_hi = field.bounds()
        points += [[u_lo, v_lo], [u_hi, v_hi]]
    points = np.asarray(points, dtype=float)
    margin = 2.0 * radius + 4.0 * resolution
    bounds = (*(points.min(axis=0) - margin), *(points.max(axis=0) + margin))
    clearance, u0, v0 = clearance_to_obstacles(
        scenario.obstacles, bounds, resolution, radius + 2.0 * resolution)
    tolerance = max(goal_tolerance, resolution)
    # From the cell holding the start: its centre is within h/√2 of it, so
    # the first segment keeps the body clear too.
    si, sj = _cells_near(start, 0.0, u0, v0, clearance.shape, resolution)
    gi, gj = _cells_near(goal, tolerance, u0, v0, clearance.shape,
                         resolution)
    goal_cells = np.zeros(clearance.shape, dtype=np.bool_)
    goal_cells[gi, gj] = True
    optimistic_free = clearance >= radius - slack
    optimistic = bool(connected4(optimistic_free, si, sj)[gi, gj].any())
    conservative_free = clearance >= radius + slack
    # Corners cut: a diagonal step's segment stays within h/√2 of one of
    # its two centres, which the conservative clearance already allows.
    cells = shortest_length(conservative_free, si, sj, goal_cells) \
        if optimistic else np.inf
    reachable = bool(np.isfinite(cells))
    return Reachability(
        reachable=reachable, optimistic=optimistic, resolution=resolution,
        path_length=float(cells * resolution) if reachable else math.nan)
