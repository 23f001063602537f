"""Runs one start of a scenario with Drake's Simulator and judges it."""

import dataclasses
import math
import time

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import EventStatus

from drake_adaptive.runs.diagram import build_diagram
from drake_adaptive.worlds.geometry import ObstacleField
from drake_adaptive.mode import Mode
from drake_adaptive.params import wrap_angle
from drake_adaptive.planners.paper import BAD_INPUT_PREFIX
from drake_adaptive.worlds.scenario import Scenario

OUTCOMES = ("reached", "collision", "timeout", "stuck", "fault")
"""``fault``: a system stopped the run on an input it cannot use (the
planner on a pose that is not finite); the reason names it."""


@dataclasses.dataclass
class SimulationResult:
    """What one run did. Arrays are sampled once per planner period, before
    that instant's updates: ``poses[k]`` is the pose at ``times[k]``;
    ``modes[k]`` and ``wheel_velocities[k]`` are what drove the robot *into*
    that pose; ``ranges[k]`` is the reading the planner uses at ``times[k]``,
    which the ring sampled at ``poses[k - 1]`` (one period of echo latency,
    see ``docs/design.md``). So ``reached`` is reported at the first sample
    whose mode is GOAL_REACHED, one period after the planner decided it."""

    scenario: str
    start_index: int
    start: list[float]
    goal: list[float]
    outcome: str
    """One of ``OUTCOMES``."""
    reason: str
    """One line on why the run ended where it did."""
    sim_time: float
    ticks: int
    """Planner periods simulated."""
    path_length: float
    min_clearance: float
    """Smallest distance (m) between the robot's body disk and any obstacle
    over the run, judged on the true geometry; negative after a collision."""
    wall_time: float
    end_pose: list[float]
    times: np.ndarray
    poses: np.ndarray
    modes: np.ndarray
    ranges: np.ndarray
    wheel_velocities: np.ndarray

    def summary(self) -> dict:
        """The scalar fields, as plain Python values (JSON-ready)."""
        return {
            "scenario": self.scenario, "start_index": self.start_index,
            "start": list(self.start), "goal": list(self.goal),
            "outcome": self.outcome, "reason": self.reason,
            "sim_time": round(self.sim_time, 6), "ticks": self.ticks,
            "path_length": round(self.path_length, 6),
            # JSON has no infinity: an obstacle-free run reads null.
            "min_clearance": (round(self.min_clearance, 6)
                              if math.isfinite(self.min_clearance) else None),
            "wall_time": round(self.wall_time, 6),
            "end_pose": [round(x, 6) for x in self.end_pose],
        }


@dataclasses.dataclass
class StuckRule:
    """When a run is judged ``stuck``, by the first of three rules:

    - *loop*: the robot is back at a pose it held at least ``loop_after``
      (s) earlier — within ``loop_distance`` (m) and ``loop_heading_deg``,
      in the same mode — and its best distance to the object has not
      improved by ``progress`` since. The planner's memory is then what it
      was, so it would go round the same loop again. A robot that stands
      still (in one mode) that long is caught too.
    - *spin*: one self-rotation turns more than ``spin_turns`` full turns
      (plus ``spin_margin_deg``) without finding an obstacle.
    - *no progress*: the best distance has not improved by ``progress`` for
      ``window`` (s). Wall following around a large obstacle moves away
      from the object for a while, so the window is long compared with one
      obstacle's perimeter at d_n/Δt = 0.04 m/s; the loop rule usually
      decides well before it.

    One self-rotation turn at v_c = 0.04 m/s takes 2πb/v_c ≈ 26 s, so
    ``loop_after`` is above that: a robot that turns once and leaves is not
    stuck."""

    window: float = 400.0
    progress: float = 0.01
    loop_after: float = 60.0
    loop_distance: float = 0.03
    loop_heading_deg: float = 10.0
    loop_sample: float = 0.5
    """Poses are remembered every this many seconds (s): at d_n/Δt the
    robot moves 2 cm in 0.5 s, well inside ``loop_distance``."""
    spin_turns: float = 1.0
    spin_margin_deg: float = 30.0


_ROTATION_MODES = (int(Mode.SELF_ROTATION_CW), int(Mode.SELF_ROTATION_CCW))


class _Judge:
    """Simulator monitor: ends the run on goal, collision or no progress.

    Collisions are judged on the true geometry (the body disk against the
    obstacles), outside the planner. To keep the per-tick cost near zero the
    judge reads the logged poses and modes every ``check_period`` seconds of
    simulated time and judges all the new samples at once; the first
    deciding sample gives the outcome's exact time and place, and the run is
    cut back to it (the robot is simulated at most ``check_period`` past
    it)."""

    def __init__(self, diagram, scenario: Scenario, stuck: StuckRule,
                 check_period: float = 5.0):
        self._pose_log = diagram.GetSubsystemByName("pose_log")
        self._mode_log = diagram.GetSubsystemByName("mode_log")
        self._plant = diagram.GetSubsystemByName("plant")
        self._field = ObstacleField(scenario.obstacles)
        self._radius = scenario.robot.body_radius
        self._goal = scenario.goal
        self._stuck = stuck
        self._check_period = check_period
        self._next_check = check_period
        self._judged = 0
        self._best = math.inf
        self._best_time = 0.0
        self._visits = {}
        self._next_visit = 0.0
        self._spin_from = None
        self._last_theta = None
        self._heading_cells = max(1, int(2.0 * math.pi / math.radians(
            stuck.loop_heading_deg)))
        self.outcome = None
        self.reason = ""
        self.end_time = None

    @staticmethod
    def _where(t, pose):
        return f"at t = {t:.1f} s, (u, v) = ({pose[0]:.3f}, {pose[1]:.3f})"

    def __call__(self, root_context):
        if root_context.get_time() < self._next_check:
            return EventStatus.Succeeded()
        self._next_check += self._check_period
        if self.check(root_context):
            return EventStatus.ReachedTermination(self._plant, self.reason)
        return EventStatus.Succeeded()

    def check(self, root_context) -> bool:
        """Judges the samples logged since the last check; True (and the
        outcome set) when the run is decided."""
        pose_log = self._pose_log.FindLog(root_context)
        mode_log = self._mode_log.FindLog(root_context)
        start = self._judged
        times = pose_log.sample_times()[start:]
        if not len(times):
            return False
        points = pose_log.data()[:2, start:].T
        thetas = pose_log.data()[2, start:]
        modes = mode_log.data()[0, start:]
        self._judged += len(times)
        # Earliest decision among the new samples, by kind.
        decisions = []
        if not self._field.empty:
            clearance = self._field.signed_distances(points) - self._radius
            hits = np.flatnonzero(clearance < 0.0)
            if len(hits):
                k = hits[0]
                decisions.append((k, "collision", "robot body hit an "
                                  "obstacle " + self._where(times[k],
                                                            points[k])))
        distances = np.hypot(points[:, 0] - self._goal[0],
                             points[:, 1] - self._goal[1])
        reached = np.flatnonzero(modes == int(Mode.GOAL_REACHED))
        if len(reached):
            k = reached[0]
            # With odometry drift the planner's "reached" is its own belief;
            # the true distance says how far off it was.
            decisions.append((k, "reached", "object reached " + self._where(
                times[k], points[k]) + f", true distance to it "
                f"{distances[k]:.3f} m"))
        for k, (t, d_ro, theta, mode) in enumerate(zip(
                times.tolist(), distances.tolist(), thetas.tolist(),
                modes.tolist())):
            if d_ro < self._best - self._stuck.progress:
                self._best, self._best_time = d_ro, t
            elif t - self._best_time > self._stuck.window:
                decisions.append((k, "stuck", (
                    f"no progress towards the object for "
                    f"{self._stuck.window:g} s {self._where(t, points[k])}; "
                    f"closest was {self._best:.3f} m")))
                break
            why = self._spinning(t, theta, int(mode))
            if why is None and t >= self._next_visit:
                self._next_visit = t + self._stuck.loop_sample
                why = self._looping(t, points[k], theta, int(mode))
            if why is not None:
                decisions.append((k, "stuck", why + " " + self._where(
                    t, points[k]) + f"; closest was {self._best:.3f} m"))
                break
        if not decisions:
            return False
        k, self.outcome, self.reason = min(decisions, key=lambda d: d[0])
        self.end_time = float(times[k])
        return True

    def _spinning(self, t, theta, mode):
        """The spin rule on one sample (see :class:`StuckRule`)."""
        last, self._last_theta = self._last_theta, theta
        if mode not in _ROTATION_MODES:
            self._spin_from = None
            return None
        if self._spin_from is None:
            # The mode of a sample drove the robot into it: the turn began
            # at the previous pose.
            self._spin_from = (t, theta if last is None else last)
            return None
        turned = abs(theta - self._spin_from[1])
        limit = 2.0 * math.pi * self._stuck.spin_turns + math.radians(
            self._stuck.spin_margin_deg)
        if turned <= limit:
            return None
        return (f"spinning in self-rotation: turned "
                f"{math.degrees(turned):.0f}° since t = "
                f"{self._spin_from[0]:.1f} s without finding the obstacle")

    def _looping(self, t, point, theta, mode):
        """The loop rule on one (remembered) sample; see :class:`StuckRule`.
        Poses are kept in a grid of cells loop_distance x loop_heading, so a
        look-up reads the 27 cells around the pose."""
        rule = self._stuck
        cell = rule.loop_distance
        heading = theta % (2.0 * math.pi)
        hcell = 2.0 * math.pi / self._heading_cells
        iu, iv = int(math.floor(point[0] / cell)), int(
            math.floor(point[1] / cell))
        ih = int(heading / hcell) % self._heading_cells
        tolerance = math.radians(rule.loop_heading_deg)
        for du in (-1, 0, 1):
            for dv in (-1, 0, 1):
                for dh in (-1, 0, 1):
                    key = (iu + du, iv + dv,
                           (ih + dh) % self._heading_cells, mode)
                    for t0, best0, u0, v0, h0 in self._visits.get(key, ()):
                        if (t - t0 >= rule.loop_after
                                and self._best > best0 - rule.progress
                                and math.hypot(point[0] - u0, point[1] - v0)
                                <= rule.loop_distance
                                and abs(wrap_angle(heading - h0))
                                <= tolerance):
                            return (f"going round a loop: back at the pose "
                                    f"held at t = {t0:.1f} s ({t - t0:.0f} s "
                                    "earlier), no closer to the object "
                                    "since,")
        self._visits.setdefault((iu, iv, ih, mode), []).append(
            (t, self._best, float(point[0]), float(point[1]), heading))
        return None


def simulate(scenario: Scenario, start_index: int = 0, *,
             t_max: float = None, stuck: StuckRule = None,
             diagram=None) -> SimulationResult:
    """Simulates one start of ``scenario`` until the object is reached, the
    robot collides, it stops making progress, or ``t_max`` (default: the
    scenario's) passes. ``diagram`` may be given pre-built (from
    :func:`build_diagram` for the same scenario and start)."""
    t_max = scenario.t_max if t_max is None else float(t_max)
    diagram = diagram or build_diagram(scenario, start_index)
    simulator = Simulator(diagram)
    judge = _Judge(diagram, scenario, stuck or StuckRule())
    simulator.set_monitor(judge)
    wall_start = time.perf_counter()
    simulator.Initialize()
    status = simulator.AdvanceTo(t_max)
    context = simulator.get_context()
    if judge.outcome is None:
        judge.check(context)
    wall_time = time.perf_counter() - wall_start
    if judge.outcome is None and status.message().startswith(
            BAD_INPUT_PREFIX):
        judge.outcome, judge.end_time = "fault", context.get_time()
        judge.reason = (f"{status.message()} at t = "
                        f"{context.get_time():.1f} s")
    if judge.outcome is None:
        judge.outcome, judge.end_time = "timeout", context.get_time()
        judge.reason = f"t_max = {t_max:g} s passed"
    logs = {name: diagram.GetSubsystemByName(name).FindLog(context)
            for name in ("pose_log", "mode_log", "ranges_log", "wheel_log")}
    times = logs["pose_log"].sample_times()
    # The judge decides a few ticks late (batched checks): cut back.
    keep = times <= judge.end_time + 1e-9
    poses = logs["pose_log"].data().T[keep]
    steps = np.diff(poses[:, :2], axis=0)
    # Over the poses the result keeps: the judge's batches run past the
    # deciding sample.
    field = ObstacleField(scenario.obstacles)
    min_clearance = math.inf if field.empty else float(
        (field.signed_distances(poses[:, :2])
         - scenario.robot.body_radius).min())
    return SimulationResult(
        scenario=scenario.name, start_index=start_index,
        start=list(scenario.starts[start_index]), goal=list(scenario.goal),
        outcome=judge.outcome, reason=judge.reason, sim_time=judge.end_time,
        ticks=int(round(judge.end_time / scenario.planner.dt)),
        path_length=float(np.hypot(steps[:, 0], steps[:, 1]).sum()),
        min_clearance=min_clearance, wall_time=wall_time,
        end_pose=[float(x) for x in poses[-1]],
        times=times[keep].copy(), poses=poses,
        modes=logs["mode_log"].data()[0][keep].astype(int),
        ranges=logs["ranges_log"].data().T[keep],
        wheel_velocities=logs["wheel_log"].data().T[keep])
