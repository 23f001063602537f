"""The vector field histogram (Borenstein & Koren, "The vector field
histogram — fast obstacle avoidance for mobile robots", IEEE Trans.
Robotics and Automation 7(3), 1991) behind the paper's ports, on any
sensor ring (the grid is marked from every beam)."""

import dataclasses
import math

import numpy as np

from drake_adaptive.mode import Mode
from drake_adaptive.params import wrap_angle
from drake_adaptive.planners._base import SonarPlanner
from drake_adaptive.planners.paper import (
    object_angle, step_towards)
from drake_adaptive.systems.beams import world_beam_angles

CELL = 0.05
"""Histogram-grid cell (m). The paper's 10 cm cell is a quarter of the
0.4 m body here; 5 cm keeps a BARN cylinder (0.15 m) in a few cells."""
GRID = 600
"""Cells per side of the grid (30 m), centred on the first pose."""
INCREMENT, DECREMENT, CAP = 3, 1, 15
"""HIMM update (Borenstein & Koren 1991, section II.A): +3 at the echo
cell on the acoustic axis, -1 on the cells before it, values in [0, 15]."""
WINDOW = 1.0
"""Radius (m) of the active window (d_max)."""
SECTOR_DEG = 5.0
SMOOTHING = 3
"""l of the smoothing (eq. 5): sectors averaged on each side."""
THRESHOLD = 4.0
"""Polar obstacle density below which a sector is a candidate."""
S_MAX = 8
"""Sectors (40°) of a wide valley."""
TURN_IN_PLACE_DEG = 90.0
"""A steering direction farther than this from the heading is turned to
in place (VFH slows down for sharp turns; the paper's controller has only
the two speeds of tracking and self-rotation)."""


@dataclasses.dataclass(frozen=True)
class VFHMemory:
    mode: Mode = Mode.MOTION_TRACKING
    """The mode of the latest period (every planner's memory has it)."""
    goal: tuple = None
    """The goal (u_o, v_o) this memory is for; None before the first step
    (every planner's memory has it)."""
    origin: tuple = None
    grid: object = None
    """(GRID, GRID) uint8 certainty values; replaced, never written, once
    stored (copy on write), so that contexts never share a changing array."""


class VFHPlanner(SonarPlanner):
    """VFH: a certainty grid built from the sonar echoes, reduced each
    period to a polar obstacle density around the robot; the robot steers
    into the candidate valley nearest the goal direction.

    .. pydrake_system::

        name: VFHPlanner
        input_ports: [pose, ranges, goal]
        output_ports: [reference, mode]

    Ports, update and goal latch as ``SonarPlanner``.

    - Certainty grid: per sonar with an echo, the cell on the beam's centre
      line at the reading (plus the mount radius) gains ``INCREMENT``, the
      cells before it lose ``DECREMENT`` (HIMM); a beam without echo clears
      its line to d_e.
    - Polar histogram (eqs. 2-4): every cell within ``WINDOW`` adds
      c²(a - b d) to its sector, a - b·WINDOW = 0; each obstacle cell is
      enlarged by the body radius plus d_s (as in VFH+, Ulrich & Borenstein
      1998), then smoothed (eq. 5).
    - Valley selection: the candidate sector nearest the goal's; a wide
      valley (more than ``S_MAX`` sectors) is entered ``S_MAX``/2 sectors
      from its near border, a narrow one at its middle. No candidate: turn
      in place.

    What the eight-sonar ring costs it: the original fires 24 sonars round
    the robot at 10 Hz; eight forward cones leave the rear and the 40° gaps
    between s1/s2 and s7/s8 unseen until the robot turns, and the grid
    holds only what one echo per cone has marked, so a valley may be open
    where no beam has looked. VFH is a local method: a trap the size of the
    window or larger holds it (judged ``stuck``).
    """

    def initial_memory(self):
        return VFHMemory()

    def step(self, memory, pose, ranges, goal):
        p = self._params
        here = (pose[0], pose[1])
        if memory.grid is None:
            memory = VFHMemory(
                origin=(here[0] - GRID * CELL / 2, here[1] - GRID * CELL / 2),
                grid=np.zeros((GRID, GRID), dtype=np.uint8))
        grid = self._updated_grid(memory, pose, ranges)
        memory = dataclasses.replace(memory, grid=grid)
        theta_o = object_angle(pose, goal)
        heading = self._steer(memory, pose, theta_o)
        if heading is None:
            # Every sector blocked: turn in place (left, say) to look.
            return memory, Mode.SELF_ROTATION_CCW, here
        if abs(wrap_angle(heading - pose[2])) > math.radians(TURN_IN_PLACE_DEG):
            # VFH reduces speed for a sharp turn; here: turn in place first,
            # so that the body does not sweep into the obstacle beside it.
            mode = (Mode.SELF_ROTATION_CCW if wrap_angle(heading - pose[2])
                    > 0 else Mode.SELF_ROTATION_CW)
            return memory, mode, here
        return memory, Mode.MOTION_TRACKING, step_towards(pose, heading,
                                                          p.d_n)

    def _cell(self, memory, x, y):
        return (int((x - memory.origin[0]) / CELL),
                int((y - memory.origin[1]) / CELL))

    def _updated_grid(self, memory, pose, ranges):
        s = self._sonar
        grid = memory.grid.astype(np.int16)
        for angle, r in zip(world_beam_angles(pose[2], s), ranges):
            c, si = math.cos(angle), math.sin(angle)
            start = s.mount_radius
            echo = r < s.max_range
            end = start + r
            for k in range(int((end - start) / CELL)):
                d = start + k * CELL
                i, j = self._cell(memory, pose[0] + d * c, pose[1] + d * si)
                if 0 <= i < GRID and 0 <= j < GRID:
                    grid[i, j] = max(0, grid[i, j] - DECREMENT)
            if echo:
                i, j = self._cell(memory, pose[0] + end * c,
                                  pose[1] + end * si)
                if 0 <= i < GRID and 0 <= j < GRID:
                    grid[i, j] = min(CAP, grid[i, j] + INCREMENT)
        return grid.astype(np.uint8)

    def _steer(self, memory, pose, theta_o):
        n = int(round(360.0 / SECTOR_DEG))
        w = int(math.ceil(WINDOW / CELL))
        ci, cj = self._cell(memory, pose[0], pose[1])
        i0, i1 = max(0, ci - w), min(GRID, ci + w + 1)
        j0, j1 = max(0, cj - w), min(GRID, cj + w + 1)
        window = memory.grid[i0:i1, j0:j1].astype(float)
        ii, jj = np.nonzero(window)
        hist = np.zeros(n)
        if len(ii):
            x = memory.origin[0] + (ii + i0 + 0.5) * CELL - pose[0]
            y = memory.origin[1] + (jj + j0 + 0.5) * CELL - pose[1]
            d = np.hypot(x, y)
            keep = (d < WINDOW) & (d > 1e-6)
            x, y, d = x[keep], y[keep], d[keep]
            c = window[ii[keep], jj[keep]]
            m = c * c * (1.0 - d / WINDOW)
            beta = np.arctan2(y, x)
            # Enlargement: a cell blocks every sector its inflated disc
            # covers, so a candidate sector is one the body fits through.
            r_enl = self._robot_clearance()
            half = np.arcsin(np.clip(r_enl / np.maximum(d, r_enl), 0, 1))
            sector = 2.0 * math.pi / n
            for b, h, mag in zip(beta, half, m):
                lo = int(math.floor((b - h) / sector))
                hi = int(math.floor((b + h) / sector))
                for k in range(lo, hi + 1):
                    hist[k % n] += mag
        # Smoothing, eq. (5).
        weights = np.array([SMOOTHING + 1 - abs(k) for k in range(
            -SMOOTHING, SMOOTHING + 1)], dtype=float)
        padded = np.concatenate((hist[-SMOOTHING:], hist, hist[:SMOOTHING]))
        smooth = np.convolve(padded, weights, mode="valid") / (
            2 * SMOOTHING + 1)
        free = smooth < THRESHOLD
        if not free.any():
            return None
        sector = 2.0 * math.pi / n
        k_t = int(math.floor(theta_o / sector)) % n
        if free.all():
            return theta_o
        # Valleys: runs of free sectors (circular).
        best = None
        for k in range(n):
            if not free[k]:
                continue
            off = min((k - k_t) % n, (k_t - k) % n)
            if best is None or off < best[0]:
                best = (off, k)
        k_n = best[1]
        # The valley that holds k_n, its two borders.
        lo = k_n
        while free[(lo - 1) % n] and (k_n - lo) < n:
            lo -= 1
        hi = k_n
        while free[(hi + 1) % n] and (hi - k_n) < n:
            hi += 1
        width = hi - lo + 1
        if width > S_MAX:
            if free[k_t] and (k_t - lo) % n >= S_MAX // 2 and (
                    hi - k_t) % n >= S_MAX // 2:
                return theta_o
            # Enter S_MAX/2 from the border nearest the goal's sector.
            near_lo = min((lo - k_t) % n, (k_t - lo) % n)
            near_hi = min((hi - k_t) % n, (k_t - hi) % n)
            k = lo + S_MAX // 2 if near_lo <= near_hi else hi - S_MAX // 2
        else:
            k = (lo + hi) / 2.0
        return (k + 0.5) * sector

    def _robot_clearance(self) -> float:
        # The ports carry no body radius; the sonars sit on the body edge.
        # Enlarged by the full d_s, one obstacle at d_s from the body masks
        # more than 120° and the robot turned back and forth in place
        # without moving (7 of 7 paper runs stuck); half of d_s keeps the
        # body clear and leaves the way past an obstacle open.
        return 0.5 * self._params.d_s + self._sonar.mount_radius
