"""The judge: how each robot's run ends, decided on the truth.

The judge is a Simulator monitor outside every robot. It reads the logged
*true* poses (the plant's, never the odometry's estimate) and the planner's
modes, and decides, per robot, the first of:

- ``collision``: the body disk overlaps the world's true geometry (a
  scenario's obstacles, or a SceneGraph's proximity geometry) or another
  robot's body disk;
- ``reached``: the planner says GOAL_REACHED and the true robot is within
  ``goal_tolerance`` of the object;
- ``missed``: the planner says GOAL_REACHED but the true robot is farther
  (odometry drift): the reason gives the true miss;
- ``stuck``: one of the :class:`StuckRule` rules.

A run that no rule decides ends ``timeout`` at ``t_max``, or ``fault`` when
any system of the diagram stops the run (``EventStatus.ReachedTermination``):
the reason names that system and gives its message. Ties at one tick go to
the earlier kind in the order collision, reached/missed, stuck.

To keep the per-tick cost near zero the judge reads the logs every
``check_period`` seconds of simulated time and judges all new samples at
once; the first deciding sample gives the outcome's exact time and place
(the run is simulated at most ``check_period`` past it and cut back).
"""

import dataclasses
import math
import typing

import numpy as np
from pydrake.systems.framework import EventStatus

from drake_adaptive.mode import Mode
from drake_adaptive.params import wrap_angle
from drake_adaptive.geometry.obstacles import ObstacleField

OUTCOMES = ("reached", "missed", "collision", "stuck", "timeout", "fault")
"""Every outcome a run can have; see the module docstring."""

DECIDED_BY_JUDGE = ("reached", "missed", "collision", "stuck")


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
      obstacle's perimeter at about 0.04 m/s; the loop rule usually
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
    """Poses are remembered every this many seconds (s): at 0.04 m/s the
    robot moves 2 cm in 0.5 s, well inside ``loop_distance``."""
    spin_turns: float = 1.0
    spin_margin_deg: float = 30.0


_ROTATION_MODES = (int(Mode.SELF_ROTATION_CW), int(Mode.SELF_ROTATION_CCW))
_GOAL_REACHED = int(Mode.GOAL_REACHED)


def where(t, point) -> str:
    """The place of a decision, as every reason gives it."""
    return f"at t = {t:.1f} s, (u, v) = ({point[0]:.3f}, {point[1]:.3f})"


# --- The true geometry of a world ---------------------------------------

class ObstacleWorld:
    """A world of planar obstacles (a scenario's), judged analytically."""

    def __init__(self, obstacles=()):
        self._field = ObstacleField(list(obstacles))

    def signed_distances(self, points: np.ndarray, root_context
                         ) -> np.ndarray:
        """Signed distance (m) from each point [u, v] to the nearest
        obstacle (negative inside); inf in a world without obstacles."""
        if self._field.empty:
            return np.full(len(points), math.inf)
        return self._field.signed_distances(points)


class SceneGraphWorld:
    """The proximity geometry registered with a SceneGraph (e.g. by
    ``add_scenario_world`` or ``add_sdf_world``), less the robots' own
    bodies, probed with ``QueryObject.ComputeSignedDistanceToPoint`` at the
    body disk's centre, at ``height`` (default: the sonar plane).

    Choices: the world is taken to be static, so it is queried at the time
    of the check, not of the sample; geometry farther than ``reach`` (m)
    reads as inf. Inside a prism the distance is to its nearest face, so a
    penetration is at most the height of the probe above the floor (0.15 m):
    the sign, which decides a collision, is always right."""

    def __init__(self, scene_graph, *, excluded=(), height: float = None,
                 reach: float = 2.0):
        if height is None:
            from drake_adaptive.systems.scenegraph_sonar import SONAR_HEIGHT
            height = SONAR_HEIGHT
        self._scene_graph = scene_graph
        self._excluded = set(excluded)
        self._height = float(height)
        self._reach = float(reach)

    def signed_distances(self, points: np.ndarray, root_context
                         ) -> np.ndarray:
        query = self._scene_graph.get_query_output_port().Eval(
            self._scene_graph.GetMyContextFromRoot(root_context))
        out = np.full(len(points), math.inf)
        probe = np.array([0.0, 0.0, self._height])
        for k, (u, v) in enumerate(points):
            probe[0], probe[1] = u, v
            for hit in query.ComputeSignedDistanceToPoint(probe,
                                                          self._reach):
                if hit.id_G not in self._excluded and hit.distance < out[k]:
                    out[k] = hit.distance
        return out


# --- One robot -----------------------------------------------------------

@dataclasses.dataclass
class JudgedRobot:
    """What the judge needs of one robot in a diagram."""

    name: str
    pose_log: object
    """VectorLogSink of the true pose [u, v, θ]."""
    mode_log: object
    """VectorLogSink of the planner's mode."""
    planner: object
    """The planner system: its ``goal`` input is the object (read at each
    check, so a goal that moves is judged against where it is now)."""
    radius: float
    goal_tolerance: float
    period: float
    """The logs' sample period (s), the planner's."""


@dataclasses.dataclass
class Verdict:
    """How one robot's run ended (None fields while undecided)."""

    outcome: typing.Optional[str] = None
    reason: str = ""
    end_time: typing.Optional[float] = None


class _RobotJudge:
    """The rules applied to one robot's samples, in order, batch by
    batch; keeps the stuck rules' memory between batches."""

    def __init__(self, robot: JudgedRobot, stuck: StuckRule):
        self.robot = robot
        self._stuck = stuck
        self._best = math.inf
        self._best_time = 0.0
        self._visits = {}
        self._next_visit = 0.0
        self._spin_from = None
        self._last_theta = None
        self._heading_cells = max(1, int(2.0 * math.pi / math.radians(
            stuck.loop_heading_deg)))
        self.verdict = Verdict()

    def judge(self, times, poses, modes, goal, clearance, contacts):
        """The first deciding sample of this batch as (k, outcome, reason),
        or None. ``clearance[k]``: body disk to world (m); ``contacts``:
        (gap array, other robot's name) per other robot."""
        points = poses[:, :2]
        decisions = []
        hits = np.flatnonzero(clearance < 0.0)
        if len(hits):
            k = int(hits[0])
            decisions.append((k, "collision", "robot body hit an obstacle "
                              + where(times[k], points[k])))
        for gaps, other in contacts:
            hits = np.flatnonzero(gaps < 0.0)
            if len(hits):
                k = int(hits[0])
                decisions.append((k, "collision", f"robot body hit robot "
                                  f"{other!r} " + where(times[k], points[k])))
        distances = np.hypot(points[:, 0] - goal[0], points[:, 1] - goal[1])
        arrived = np.flatnonzero(modes == _GOAL_REACHED)
        if len(arrived):
            k = int(arrived[0])
            tolerance = self.robot.goal_tolerance
            if distances[k] <= tolerance + 1e-9:
                decisions.append((k, "reached", "object reached " + where(
                    times[k], points[k]) + f", true distance to it "
                    f"{distances[k]:.3f} m"))
            else:
                decisions.append((k, "missed", (
                    "the planner believes it reached the object "
                    + where(times[k], points[k]) + f", but the true robot "
                    f"is {distances[k]:.3f} m from it (goal_tolerance "
                    f"{tolerance:g} m)")))
        stuck = self._stuck_decision(times, points, poses[:, 2], modes,
                                     distances)
        if stuck is not None:
            decisions.append(stuck)
        if not decisions:
            return None
        # min() keeps the first of equal ticks: collision, then
        # reached/missed, then stuck.
        return min(decisions, key=lambda d: d[0])

    def _stuck_decision(self, times, points, thetas, modes, distances):
        for k, (t, d_ro, theta, mode) in enumerate(zip(
                times.tolist(), distances.tolist(), thetas.tolist(),
                modes.tolist())):
            if d_ro < self._best - self._stuck.progress:
                self._best, self._best_time = d_ro, t
            elif t - self._best_time > self._stuck.window:
                return (k, "stuck", (
                    f"no progress towards the object for "
                    f"{self._stuck.window:g} s {where(t, points[k])}; "
                    f"closest was {self._best:.3f} m"))
            why = self._spinning(t, theta, int(mode))
            if why is None and t >= self._next_visit:
                self._next_visit = t + self._stuck.loop_sample
                why = self._looping(t, points[k], theta, int(mode))
            if why is not None:
                return (k, "stuck", why + " " + where(t, points[k])
                        + f"; closest was {self._best:.3f} m")
        return None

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


# --- The monitor ---------------------------------------------------------

class Judge:
    """Simulator monitor judging every robot of one diagram (see the
    module docstring); stops the run once every robot is decided.

    ``robots`` must share one sample period (so their logs line up sample
    for sample, which robot–robot contact needs); ``world`` is an
    :class:`ObstacleWorld` or :class:`SceneGraphWorld`. A robot decided
    (e.g. reached) stays in the world: a robot that drives into it later
    collides. Contact between two robots is a collision for each of them
    still undecided at that tick."""

    def __init__(self, robots: typing.Sequence[JudgedRobot], *, world,
                 stuck: StuckRule = None, check_period: float = 5.0,
                 stop_system=None):
        if not robots:
            raise ValueError("robots: the judge needs at least one robot")
        periods = {round(r.period, 12) for r in robots}
        if len(periods) != 1:
            raise ValueError(f"robots: every robot must log at one period "
                             f"to be judged together, got {sorted(periods)}")
        if not (math.isfinite(check_period) and check_period > 0.0):
            raise ValueError(f"check_period must be positive and finite, got "
                             f"{check_period!r}")
        stuck = stuck or StuckRule()
        self._judges = [_RobotJudge(r, stuck) for r in robots]
        self._world = world
        self._check_period = check_period
        self._next_check = check_period
        self._judged = 0
        # The monitor's stop needs a system to name; the run's own outcome
        # comes from the verdicts, never from it.
        self._stop_system = stop_system or robots[0].planner
        self.message = "judge: every robot's run is decided"

    @property
    def verdicts(self) -> list[Verdict]:
        return [j.verdict for j in self._judges]

    @property
    def decided(self) -> bool:
        return all(v.outcome is not None for v in self.verdicts)

    def __call__(self, root_context):
        if root_context.get_time() < self._next_check:
            return EventStatus.Succeeded()
        self._next_check += self._check_period
        if self.check(root_context):
            return EventStatus.ReachedTermination(self._stop_system,
                                                  self.message)
        return EventStatus.Succeeded()

    def check(self, root_context) -> bool:
        """Judges the samples logged since the last check; True once every
        robot is decided (each verdict then set)."""
        start = self._judged
        logs = []
        for j in self._judges:
            pose_log = j.robot.pose_log.FindLog(root_context)
            mode_log = j.robot.mode_log.FindLog(root_context)
            logs.append((pose_log.sample_times()[start:],
                         pose_log.data()[:, start:].T,
                         mode_log.data()[0, start:]))
        count = min(len(times) for times, _, _ in logs)
        if count == 0:
            return self.decided
        self._judged += count
        for j, (times, poses, modes) in zip(self._judges, logs):
            if j.verdict.outcome is not None:
                continue
            times, poses, modes = times[:count], poses[:count], modes[:count]
            clearance = self._world.signed_distances(
                poses[:, :2], root_context) - j.robot.radius
            contacts = [(self.gaps(j, other, poses, logs[n][1][:count]),
                         other.robot.name)
                        for n, other in enumerate(self._judges)
                        if other is not j]
            goal = j.robot.planner.get_goal_input_port().Eval(
                j.robot.planner.GetMyContextFromRoot(root_context))
            decision = j.judge(times, poses, modes, goal, clearance,
                               contacts)
            if decision is not None:
                k, outcome, reason = decision
                j.verdict = Verdict(outcome, reason, float(times[k]))
        return self.decided

    @staticmethod
    def gaps(judge, other, poses, other_poses) -> np.ndarray:
        """Gap (m) between two body disks, sample by sample; < 0 overlap."""
        return (np.hypot(poses[:, 0] - other_poses[:, 0],
                         poses[:, 1] - other_poses[:, 1])
                - judge.robot.radius - other.robot.radius)
