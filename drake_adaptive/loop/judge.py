"""The judge: how each robot's run ends, decided on the truth.

The judge is a Simulator monitor outside every robot. It reads the logged
*true* poses (the plant's, never the odometry's estimate), the planner's
modes and the goal the planner was given, and decides, per robot, the first
of:

- ``collision``: the body disk, swept along the motion between two samples
  (:func:`swept_points`, on the unwrapped heading: a turn of more than π
  between samples is swept the way it was driven), overlaps the world's true geometry (a scenario's
  obstacles, or a SceneGraph's proximity geometry as planar footprints,
  :func:`scene_graph_footprints`) or another robot's swept body disk (the
  two moved together at the finer of their two sub-steps, so that a fast
  robot passing a parked one is seen by both);
- ``reached``: the robot arrived by the criteria's success rule (default:
  the planner says GOAL_REACHED) and the true robot is within the
  criteria's ``goal_tolerance`` of the goal *at that sample* (under the
  ``arrived`` rule: anywhere along the motion swept into that sample, so
  a goal driven through between two samples is reached);
- ``missed``: the planner says GOAL_REACHED but the true robot is farther
  (odometry drift, or a planner tolerance wider than the judge's): the
  reason gives the true miss;
- ``stuck``: one of the :class:`StuckRule` rules.

What ``reached`` means is the :class:`JudgeCriteria`'s, handed to the judge
by the suite that runs it, never a parameter of the planner under test.

A run that no rule decides ends ``timeout`` at ``t_max``, or ``fault`` when
any system of the diagram stops the run (``EventStatus.ReachedTermination``):
the reason names that system and gives its message. Ties at one tick go to
the earlier kind in the order collision, reached/missed, stuck.

Beside its own outcome the judge keeps, per robot, BARN's success rule
(``barn_time``: the first sample within ``barn_goal_radius`` of the goal,
before any collision) and the smallest swept clearance.

To keep the per-tick cost near zero the judge reads the logs every
``check_period`` seconds of simulated time and judges all new samples at
once; the first deciding sample gives the outcome's time and place (the run
is simulated at most ``check_period`` past it and cut back). The same rules
judge arrays that did not come from a Simulator (navground's runs,
:meth:`Judge.judge_samples`).
"""

import dataclasses
import math
import typing

import numpy as np
from pydrake.systems.framework import EventStatus

from drake_adaptive.geometry.obstacles import Circle, ObstacleField, Polygon
from drake_adaptive.mode import Mode
from drake_adaptive.params import JUDGE_GOAL_TOLERANCE, wrap_angle
from drake_adaptive.systems.robot_geometry import BODY_HEIGHT

OUTCOMES = ("reached", "missed", "collision", "stuck", "timeout", "fault")
"""Every outcome a run can have; see the module docstring."""

SUCCESS_RULES = ("declared", "arrived")
"""``declared``: the planner says GOAL_REACHED and the true robot is within
the tolerance then (a robot must know it arrived); ``arrived``: the first
sample within the tolerance, whatever the planner says."""

GOAL_TOLERANCE = JUDGE_GOAL_TOLERANCE
"""The judge's default goal tolerance (m), :data:`~drake_adaptive.params.
JUDGE_GOAL_TOLERANCE`."""


@dataclasses.dataclass(frozen=True)
class JudgeCriteria:
    """What the judge calls arriving and touching; owned by the suite (or
    caller) that runs the robot, never by the planner under test."""

    goal_tolerance: float = GOAL_TOLERANCE
    """``reached`` is within this (m) of the goal, at the sample where the
    success rule says the robot arrived."""
    body_radius: float = 0.2
    """The body disk (m) collisions are judged with: the robot's own."""
    body_height: float = BODY_HEIGHT
    """The body's height (m) above the floor: SceneGraph geometry counts
    when it overlaps [0, body_height] in height."""
    success: str = "declared"
    """One of :data:`SUCCESS_RULES`."""
    barn_goal_radius: float = 1.0
    """BARN's success: within this (m) of the goal, no collision before."""
    barn_time_limit: float = 100.0
    """BARN's time limit (s): arriving later is a BARN failure."""
    max_substep: float = 0.01
    """The swept check's step (m of travel): between two samples the body
    is checked at least every this far along the arc driven."""

    def __post_init__(self):
        for name in ("goal_tolerance", "body_radius", "body_height",
                     "barn_goal_radius", "barn_time_limit", "max_substep"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float))
                    and not isinstance(value, bool) and math.isfinite(value)
                    and value > 0.0):
                raise ValueError(f"JudgeCriteria.{name} must be positive "
                                 f"and finite, got {value!r}")
        if self.success not in SUCCESS_RULES:
            raise ValueError(f"JudgeCriteria.success must be one of "
                             f"{', '.join(SUCCESS_RULES)}, got "
                             f"{self.success!r}")

    @classmethod
    def for_robot(cls, robot, **changes) -> "JudgeCriteria":
        """The default criteria for a robot of ``RobotParams`` ``robot``:
        its body radius, the judge's own tolerance."""
        if not hasattr(robot, "body_radius"):
            raise TypeError(f"JudgeCriteria.for_robot: robot must be a "
                            f"RobotParams, got {type(robot).__name__} "
                            f"{robot!r}")
        return cls(body_radius=float(robot.body_radius), **changes)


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

    def __post_init__(self):
        # inf turns a rule off (benchmarks/timing.py does); NaN, text and
        # negative values have no meaning.
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if not (isinstance(value, (int, float))
                    and not isinstance(value, bool) and value >= 0.0):
                raise ValueError(f"StuckRule.{f.name} must be a number >= 0 "
                                 f"(inf: never), got {value!r}")
        # The loop rule's grid and clock: a zero cell or sample has no
        # pose in it (it divided by zero), an infinite one holds every
        # pose (every stand would be a loop); its off switch is
        # loop_after = inf.
        for name in ("loop_distance", "loop_heading_deg", "loop_sample"):
            value = getattr(self, name)
            if not 0.0 < value < math.inf:
                raise ValueError(f"StuckRule.{name} must be a finite number "
                                 f"> 0 (loop_after = inf turns the loop "
                                 f"rule off), got {value!r}")


_ROTATION_MODES = (int(Mode.SELF_ROTATION_CW), int(Mode.SELF_ROTATION_CCW))
_GOAL_REACHED = int(Mode.GOAL_REACHED)


def where(t, point) -> str:
    """The place of a decision, as every reason gives it."""
    return f"at t = {t:.1f} s, (u, v) = ({point[0]:.3f}, {point[1]:.3f})"


# --- The motion between two samples --------------------------------------

def _sinc(x):
    """sin(x)/x, 1 at 0."""
    return np.sinc(np.asarray(x) / math.pi)


def turns(poses: np.ndarray) -> np.ndarray:
    """The turn (rad) from each pose [u, v, θ] of ``poses`` to the next, on
    the heading as logged: the plant's θ is not wrapped (it counts whole
    turns), so a turn of more than π between two samples is the turn the
    robot drove, not its wrapped remainder. A source whose headings are
    wrapped unwraps them before judging (the navground peer's
    :mod:`~drake_adaptive.benchmarks.peers`, whose turn per sample is
    bounded well below π).

    Choice: a turn of a whole turn or more between two samples is refused
    (``ValueError``): the two poses then no longer determine the arc (a
    full circle of any radius ends where it began). Validation keeps every
    scenario below that: a period turns at most v_max·Δt/b, bounded by
    :data:`~drake_adaptive.params.MAX_TURN_PER_PERIOD`."""
    turn = np.diff(poses[:, 2])
    if len(turn) and not np.all(np.abs(turn) < 2.0 * math.pi):
        k = int(np.flatnonzero(~(np.abs(turn) < 2.0 * math.pi))[0])
        raise ValueError(f"the heading turns {turn[k]:.3g} rad between two "
                         "samples: a whole turn or more, which the two "
                         "poses do not determine the arc of")
    return turn


def arc_lengths(poses: np.ndarray) -> np.ndarray:
    """Length (m) of the arc from each pose [u, v, θ] of ``poses`` to the
    next: the constant-(v, ω) arc of eq. (2) through both (chord / sinc of
    half the turn; see :func:`swept_points`). The turn is below a whole
    turn (:func:`turns`), so the sinc is positive."""
    chord = np.hypot(np.diff(poses[:, 0]), np.diff(poses[:, 1]))
    return chord / _sinc(0.5 * turns(poses))


def substep_counts(poses: np.ndarray, max_substep: float) -> np.ndarray:
    """Sub-steps of each interval between consecutive ``poses`` so that
    none is longer than ``max_substep`` (m) of travel (at least 1)."""
    lengths = arc_lengths(poses)
    return np.maximum(1, np.ceil(lengths / max_substep - 1e-9)).astype(int)


def swept_points(poses: np.ndarray, counts: np.ndarray):
    """Points along the motion between consecutive ``poses`` (n + 1 of
    them): interval k (from pose k to k + 1) in ``counts[k]`` equal steps
    of its arc, its end included, its start not. Returns (points [M, 2],
    interval [M], fraction s in (0, 1] [M]).

    The motion is the plant's: eq. (2) with the wheel speeds held over the
    period is an arc of constant curvature (``systems/plant.py``,
    ``integrate_arc``). In complex numbers, from z0 heading θ0 with turn τ
    over the period, the point at fraction s is z0 + L s sinc(sτ/2)
    e^{i(θ0 + sτ/2)} (L the arc length, signed by the direction of
    travel); written through the chord Δz = z(1) - z0 this is
    z0 + Δz · s sinc(sτ/2)/sinc(τ/2) · e^{i(s-1)τ/2}, which needs only the
    two logged poses, passes through both even where the motion was not
    an exact arc (a peer's own kinematics), and is exact where it was.
    τ is the unwrapped turn (:func:`turns`): a turn past π sweeps the long
    way round, as the robot did."""
    counts = np.asarray(counts, dtype=int)
    interval = np.repeat(np.arange(len(counts)), counts)
    first = np.cumsum(counts) - counts
    s = (np.arange(len(interval)) - first[interval] + 1) / counts[interval]
    z = poses[:, 0] + 1j * poses[:, 1]
    dz = np.diff(z)[interval]
    tau = turns(poses)[interval]
    shape = s * _sinc(0.5 * s * tau) / _sinc(0.5 * tau)
    points = z[:-1][interval] + dz * shape * np.exp(0.5j * (s - 1.0) * tau)
    return np.column_stack((points.real, points.imag)), interval, s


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


def scene_graph_footprints(query, *, excluded=(), low: float = 0.0,
                           high: float = BODY_HEIGHT) -> list:
    """The planar footprint of every proximity geometry of a SceneGraph
    ``query`` (QueryObject) that overlaps the height band [low, high] (the
    robot body's), except the ``excluded`` GeometryIds: a vertical cylinder
    is its circle, a sphere the circle of its widest slice in the band, and
    every other shape (boxes, convex prisms, meshes, capsules, tilted
    cylinders) the convex hull of its vertices projected on the floor
    (exact for vertical prisms, which is every world here builds; a
    superset of the slice otherwise). A half space whose normal is +z at
    or below the floor is the floor and is left out.

    This is the one place the SceneGraph world's collision geometry is
    read (a robot that is itself SceneGraph geometry adds its ids to
    ``excluded``)."""
    import shapely
    from pydrake.geometry import (
        Box, Capsule, Convex, Cylinder, Ellipsoid, HalfSpace, Mesh, Role,
        Sphere)
    inspector = query.inspector()
    excluded = set(excluded)
    out = []
    for geometry in inspector.GetAllGeometryIds(Role.kProximity):
        if geometry in excluded:
            continue
        shape = inspector.GetShape(geometry)
        pose = query.GetPoseInWorld(geometry)
        rotation = pose.rotation().matrix()
        origin = pose.translation()
        if isinstance(shape, HalfSpace):
            if rotation[2, 2] > 1.0 - 1e-9 and origin[2] <= low:
                continue
            raise ValueError(f"SceneGraph geometry "
                             f"{inspector.GetName(geometry)!r}: a half space "
                             "other than the floor cannot be judged")
        if isinstance(shape, Sphere):
            r, z = shape.radius(), origin[2]
            gap = max(low - z, z - high, 0.0)
            if gap < r:
                out.append(Circle(center=[float(origin[0]),
                                          float(origin[1])],
                                  radius=float(math.sqrt(r * r - gap * gap))))
            continue
        if isinstance(shape, Cylinder) and rotation[2, 2] > 1.0 - 1e-9:
            half = 0.5 * shape.length()
            if origin[2] - half < high and origin[2] + half > low:
                out.append(Circle(center=[float(origin[0]),
                                          float(origin[1])],
                                  radius=float(shape.radius())))
            continue
        if isinstance(shape, Box):
            x, y, z = 0.5 * shape.width(), 0.5 * shape.depth(), \
                0.5 * shape.height()
            local = np.array([[sx * x, sy * y, sz * z] for sx in (-1, 1)
                              for sy in (-1, 1) for sz in (-1, 1)])
        elif isinstance(shape, (Convex, Mesh)):
            local = np.asarray(shape.GetConvexHull().vertices(), float)
        elif isinstance(shape, Cylinder):
            angles = np.linspace(0.0, 2.0 * math.pi, 32, endpoint=False)
            ring = np.column_stack((shape.radius() * np.cos(angles),
                                    shape.radius() * np.sin(angles)))
            half = 0.5 * shape.length()
            local = np.vstack([np.column_stack((ring, np.full(32, h)))
                               for h in (-half, half)])
        elif isinstance(shape, (Capsule, Ellipsoid)):
            if isinstance(shape, Capsule):
                r = shape.radius()
                extent = (r, r, 0.5 * shape.length() + r)
            else:
                extent = (shape.a(), shape.b(), shape.c())
            # Its bounding box: a superset, as the docstring says.
            local = np.array([[sx * extent[0], sy * extent[1],
                               sz * extent[2]] for sx in (-1, 1)
                              for sy in (-1, 1) for sz in (-1, 1)])
        else:
            raise ValueError(f"SceneGraph geometry "
                             f"{inspector.GetName(geometry)!r}: shape "
                             f"{type(shape).__name__} cannot be judged")
        world = local @ rotation.T + origin
        if world[:, 2].min() >= high or world[:, 2].max() <= low:
            continue
        hull = shapely.MultiPoint(world[:, :2]).convex_hull
        if hull.geom_type != "Polygon":
            continue  # A sliver of no area: nothing to touch.
        vertices = [[float(u), float(v)] for u, v in
                    list(hull.exterior.coords)[:-1]]
        out.append(Polygon(vertices=vertices))
    return out


class SceneGraphWorld:
    """The proximity geometry registered with a SceneGraph (e.g. by
    ``add_scenario_world`` or ``add_sdf_world``), less the robots' own
    bodies: each geometry that overlaps the body's height band is judged
    by its planar footprint (:func:`scene_graph_footprints`), analytically,
    against the body disk wherever it is.

    Choice: the world is taken to be static, so its footprints are read
    once, at the first check (geometry that moves later is judged where it
    was then)."""

    def __init__(self, scene_graph, *, excluded=(), height: float = None):
        self._scene_graph = scene_graph
        self._excluded = set(excluded)
        self._height = BODY_HEIGHT if height is None else float(height)
        self._world = None

    def signed_distances(self, points: np.ndarray, root_context
                         ) -> np.ndarray:
        if self._world is None:
            query = self._scene_graph.get_query_output_port().Eval(
                self._scene_graph.GetMyContextFromRoot(root_context))
            self._world = ObstacleWorld(scene_graph_footprints(
                query, excluded=self._excluded, high=self._height))
        return self._world.signed_distances(points, root_context)


# --- One robot -----------------------------------------------------------

@dataclasses.dataclass
class JudgedRobot:
    """What the judge needs of one robot in a diagram (the three logs may
    be None for a robot whose samples are handed to
    :meth:`Judge.judge_samples` directly)."""

    name: str
    pose_log: object
    """VectorLogSink of the true pose [u, v, θ]."""
    mode_log: object
    """VectorLogSink of the planner's mode."""
    goal_log: object
    """VectorLogSink of the goal [u_o, v_o] the planner is given: a goal
    that moves is judged against where it was at each sample."""
    criteria: JudgeCriteria
    period: float
    """The logs' sample period (s), the planner's."""


@dataclasses.dataclass
class Verdict:
    """How one robot's run ended (None fields while undecided)."""

    outcome: typing.Optional[str] = None
    reason: str = ""
    end_time: typing.Optional[float] = None
    min_clearance: float = math.inf
    """Smallest gap (m) between the swept body and the world or another
    robot, up to the deciding sample; negative after a collision."""
    barn_time: typing.Optional[float] = None
    """BARN's arrival: the first sample within ``barn_goal_radius`` of the
    goal with no collision before it (None: never)."""
    barn_success: bool = False
    """BARN's success rule: ``barn_time`` within ``barn_time_limit``."""


class _RobotJudge:
    """The rules applied to one robot's samples, in order, batch by
    batch; keeps the stuck rules' memory and the last sample (where the
    next batch's first motion starts) between batches."""

    def __init__(self, robot: JudgedRobot, stuck: StuckRule):
        self.robot = robot
        self.criteria = robot.criteria
        self._stuck = stuck
        self._best = math.inf
        self._best_time = 0.0
        self._visits = {}
        self._next_visit = 0.0
        self._spin_from = None
        self._last_theta = None
        self._heading_cells = max(1, int(2.0 * math.pi / math.radians(
            stuck.loop_heading_deg)))
        self.last = None
        """(time, pose) of the last sample judged, or None."""
        self.verdict = Verdict()

    def motion(self, times, poses):
        """(times, poses) with the previous batch's last sample in front
        (the first sample doubled at the start): interval k ends at
        sample k of this batch."""
        if self.last is None:
            t0, p0 = times[0], poses[0]
        else:
            t0, p0 = self.last
        return (np.concatenate(([t0], times)),
                np.vstack((np.asarray(p0, float)[None, :], poses)))

    def judge(self, times, poses, modes, goals, hits, clearances, sweep):
        """Decides on this batch: ``hits`` are candidate collisions
        (k, reason) found by the swept check; ``clearances`` (interval,
        gap) arrays of every swept gap; ``sweep`` the motion's start and
        swept points (``(start [2], points, interval, s)``, see
        :func:`swept_points`). Sets the verdict when a rule decides."""
        points = poses[:, :2]
        decisions = list(hits)
        distances = np.hypot(points[:, 0] - goals[:, 0],
                             points[:, 1] - goals[:, 1])
        criteria = self.criteria
        if criteria.success == "declared":
            arrived = np.flatnonzero(modes == _GOAL_REACHED)
            where_arrived = points
        else:
            distances, where_arrived = _closest_approach(goals, *sweep)
            arrived = np.flatnonzero(distances <= criteria.goal_tolerance
                                     + 1e-9)
        if len(arrived):
            k = int(arrived[0])
            tolerance = criteria.goal_tolerance
            if distances[k] <= tolerance + 1e-9:
                decisions.append((k, "reached", "object reached " + where(
                    times[k], where_arrived[k]) + f", true distance to it "
                    f"{distances[k]:.3f} m"))
            else:
                decisions.append((k, "missed", (
                    "the planner believes it reached the object "
                    + where(times[k], points[k]) + f", but the true robot "
                    f"is {distances[k]:.3f} m from it (the judge's goal "
                    f"tolerance {tolerance:g} m)")))
        stuck = self._stuck_decision(times, points, poses[:, 2], modes,
                                     distances)
        if stuck is not None:
            decisions.append(stuck)
        # min() keeps the first of equal ticks: collision, then
        # reached/missed, then stuck.
        decision = min(decisions, key=lambda d: d[0]) if decisions else None
        last = len(times) - 1 if decision is None else decision[0]
        for interval, gaps in clearances:
            upto = gaps[interval <= last]
            if len(upto):
                self.verdict.min_clearance = min(
                    self.verdict.min_clearance, float(upto.min()))
        if self.verdict.barn_time is None:
            near = np.flatnonzero(distances[:last + 1]
                                  <= criteria.barn_goal_radius)
            if len(near) and not (decision is not None
                                  and decision[1] == "collision"
                                  and near[0] == last):
                t = float(times[int(near[0])])
                self.verdict.barn_time = t
                self.verdict.barn_success = t <= criteria.barn_time_limit \
                    + 1e-9
        if decision is not None:
            k, outcome, reason = decision
            self.verdict.outcome, self.verdict.reason = outcome, reason
            self.verdict.end_time = float(times[k])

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

def _closest_approach(goals, start, points, interval, s):
    """Per interval (ending at sample k), the smallest distance from the
    goal of sample k to the motion swept into it, and the point where it
    is smallest: the polyline through the swept points, each sub-step a
    segment. Under the ``arrived`` rule a robot that drives through the
    goal between two samples has arrived, though neither sample is within
    the tolerance."""
    count = len(goals)
    ends = points
    begins = np.vstack((np.asarray(start, float)[None, :2], points[:-1]))
    goal = goals[interval]
    step = ends - begins
    length2 = np.einsum("ij,ij->i", step, step)
    along = np.einsum("ij,ij->i", goal - begins, step)
    fraction = np.clip(np.divide(along, length2, out=np.zeros_like(along),
                                 where=length2 > 0.0), 0.0, 1.0)
    nearest = begins + fraction[:, None] * step
    gaps = np.hypot(*(nearest - goal).T)
    best = np.full(count, np.inf)
    np.minimum.at(best, interval, gaps)
    # The first sub-step of each interval where that smallest gap is.
    at_best = np.flatnonzero(gaps <= best[interval])
    _, first = np.unique(interval[at_best], return_index=True)
    return best, nearest[at_best[first]]


def _first_contact(gaps, points, interval, s, times, text):
    """The collision decision of the first swept point with a negative
    gap, or None: at the sample that ends its interval, the reason giving
    the point and time of first contact."""
    inside = np.flatnonzero(gaps < 0.0)
    if not len(inside):
        return None
    m = int(inside[0])
    k = int(interval[m])
    t = times[k] + s[m] * (times[k + 1] - times[k])
    reason = f"{text} {where(t, points[m])}"
    if s[m] < 1.0:
        reason += (f" (swept between the samples at t = {times[k]:.1f} and "
                   f"{times[k + 1]:.1f} s)")
    return (k, "collision", reason)


class Judge:
    """Simulator monitor judging every robot of one diagram (see the
    module docstring); stops the run once every robot is decided, naming
    ``stop_system``.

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
        self._stop_system = stop_system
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
            goal_log = j.robot.goal_log.FindLog(root_context)
            logs.append((pose_log.sample_times()[start:],
                         pose_log.data()[:, start:].T,
                         mode_log.data()[0, start:],
                         goal_log.data()[:, start:].T))
        count = min(min(len(part) for part in log) for log in logs)
        if count == 0:
            return self.decided
        self._judged += count
        return self.judge_samples(
            [tuple(part[:count] for part in log) for log in logs],
            root_context)

    def judge_samples(self, batches, root_context=None) -> bool:
        """Judges one batch of new samples per robot: ``batches[k]`` is
        (times [n], poses [n, 3], modes [n], goals [n, 2]) of robot k, the
        same n and times for all. True once every robot is decided."""
        motions = [j.motion(times, poses)
                   for j, (times, poses, _, _) in zip(self._judges, batches)]
        counts = [substep_counts(poses, j.criteria.max_substep)
                  for j, (_, poses) in zip(self._judges, motions)]
        for k, j in enumerate(self._judges):
            if j.verdict.outcome is not None:
                continue
            times, poses, modes, goals = batches[k]
            hits, clearances = [], []
            sweep = swept_points(motions[k][1], counts[k])
            world = self._swept_world_contact(j, motions[k], sweep,
                                              root_context)
            clearances.append(world[1])
            if world[0] is not None:
                hits.append(world[0])
            for n, other in enumerate(self._judges):
                if n == k:
                    continue
                hit, gaps = self._swept_robot_contact(
                    j, other, motions[k], motions[n],
                    np.maximum(counts[k], counts[n]))
                clearances.append(gaps)
                if hit is not None:
                    hits.append(hit)
            # The motion's interval k ends at sample k of this batch: drop
            # the interval in front (the previous batch's last sample).
            j.judge(times, poses, modes, goals, hits, clearances,
                    (motions[k][1][0, :2], *sweep))
        for j, (times, poses, _, _) in zip(self._judges, batches):
            j.last = (float(times[-1]), np.array(poses[-1], float))
        return self.decided

    def _swept_world_contact(self, judge, motion, sweep, root_context):
        """The swept body of ``judge``'s robot (``sweep``: its
        :func:`swept_points`) against the world: (first collision or None,
        (interval, gap) of every swept point)."""
        times, _ = motion
        points, interval, s = sweep
        gaps = self._world.signed_distances(points, root_context) - \
            judge.criteria.body_radius
        return (_first_contact(gaps, points, interval, s, times,
                               "robot body hit an obstacle"),
                (interval, gaps))

    @staticmethod
    def _swept_robot_contact(judge, other, motion, other_motion, counts):
        """Two swept body disks, moved together sub-step by sub-step."""
        times, poses = motion
        points, interval, s = swept_points(poses, counts)
        others, _, _ = swept_points(other_motion[1], counts)
        gaps = (np.hypot(points[:, 0] - others[:, 0],
                         points[:, 1] - others[:, 1])
                - judge.criteria.body_radius - other.criteria.body_radius)
        return (_first_contact(gaps, points, interval, s, times,
                               f"robot body hit robot {other.robot.name!r}"),
                (interval, gaps))
