"""TangentBug (Kamon, Rivlin & Rimon, "TangentBug: a range-sensor-based
navigation algorithm", IJRR 17(9), 1998) behind the paper's ports, on any
sensor ring."""

import dataclasses
import math

from drake_adaptive.mode import Mode
from drake_adaptive.params import wrap_angle
from drake_adaptive.planners._base import SonarPlanner, distance_to_object
from drake_adaptive.planners._follow import beam_covering, follow, turn_side
from drake_adaptive.planners.bug2 import blocked
from drake_adaptive.planners.paper import (
    object_angle, step_towards)
from drake_adaptive.systems.beams import echo_points, world_beam_angles

TO_GOAL, FOLLOW = "to_goal", "follow"

HEURISTIC_RISE = 0.1
"""Motion to the goal gives way to boundary following when the heuristic
distance d(x, O) + d(O, goal) rises this much (m, = l of eq. 8) above its
least value: the local minimum of the paper. A tolerance is needed because
the eight discrete endpoints make the heuristic jump as cones open and
close."""


@dataclasses.dataclass(frozen=True)
class TangentBugMemory:
    mode: Mode = Mode.MOTION_TRACKING
    """The mode of the latest period (every planner's memory has it)."""
    goal: tuple = None
    """The goal (u_o, v_o) this memory is for; None before the first step
    (every planner's memory has it)."""
    phase: str = TO_GOAL
    h_min: float = math.inf
    d_followed: float = math.inf
    t_r: int = 1
    side: float = 1.0
    rotation: object = None


def free_way(pose, ranges, goal, sonar):
    """(free, d_reach): whether the sonar cone that holds the direction of
    the goal shows no echo nearer than the goal, and the distance to the
    goal of the farthest point T seen free along that line (the disc of
    radius d_e, or the goal itself). A goal direction no cone covers is not
    free (it cannot be seen)."""
    d_ro = distance_to_object(pose, goal)
    bearing = wrap_angle(object_angle(pose, goal) - pose[2])
    i = beam_covering(bearing, sonar)
    if i is None:
        return False, math.inf
    reach = sonar.mount_radius + ranges[i]
    if ranges[i] >= sonar.max_range or reach >= d_ro:
        return True, max(0.0, d_ro - reach)
    return False, d_ro - reach


class TangentBugPlanner(SonarPlanner):
    """TangentBug: motion to the goal through the local tangent graph seen
    by the range sensors, boundary following at a local minimum, leaving the
    boundary when d_reach < d_followed.

    .. pydrake_system::

        name: TangentBugPlanner
        input_ports: [pose, ranges, goal]
        output_ports: [reference, mode]

    Ports, update and goal latch as ``SonarPlanner``.

    - *Local tangent graph.* The range function is sampled by eight cones.
      The endpoints O_i are the points at d_e along every cone with no echo
      (a free direction) and T, the goal, when its cone is free. The robot
      heads for the O_i that minimises d(x, O_i) + d(O_i, goal).
    - *Boundary following* starts when that heuristic has risen
      ``HEURISTIC_RISE`` above its least value, or an obstacle is within
      d_s in front (the hit of a robot that must not touch), in the
      direction of the endpoint last chosen, with the paper's follower.
      d_followed is the least distance to the goal of any echo point seen
      while following; the robot leaves when the goal's cone is free and
      d_reach < d_followed - ``params.leave_margin``.

    What the eight-sonar ring costs it: the original assumes a continuous
    range function over 360°; eight 30° cones over ±105° give eight
    directions, a blind rear, and a free cone is not a free corridor for
    a 0.4 m body; an endpoint is only as exact as the cone. Without a loop
    test (the paper's global one needs the whole boundary) a robot
    following an obstacle that encloses the goal is judged ``stuck``.
    """

    def initial_memory(self):
        return TangentBugMemory()

    def step(self, memory, pose, ranges, goal):
        p, s = self._params, self._sonar
        d_ro = distance_to_object(pose, goal)
        theta_o = object_angle(pose, goal)
        free, d_reach = free_way(pose, ranges, goal, s)
        if memory.phase == TO_GOAL:
            heading, h, side = self._best_endpoint(pose, ranges, goal, free)
            h_min = min(memory.h_min, h)
            if (h <= h_min + HEURISTIC_RISE
                    and not blocked(ranges, params=p, sonar=s)):
                return (dataclasses.replace(memory, h_min=h_min, side=side),
                        Mode.MOTION_TRACKING,
                        step_towards(pose, heading, p.d_n))
            memory = dataclasses.replace(
                memory, phase=FOLLOW, t_r=turn_side(side),
                d_followed=d_ro, rotation=None)
        # Boundary following.
        d_followed = min(memory.d_followed, self._nearest_echo(
            pose, ranges, goal))
        if free and d_reach < d_followed - p.leave_margin and not blocked(
                ranges, params=p, sonar=s):
            return (dataclasses.replace(memory, phase=TO_GOAL,
                                        h_min=math.inf, d_followed=math.inf),
                    Mode.MOTION_TRACKING, step_towards(pose, theta_o, p.d_n))
        mode, reference, rotation = follow(
            pose, ranges, memory.t_r, memory.rotation, params=p, sonar=s)
        if rotation is not None and rotation.turned >= 2.0 * math.pi:
            return (dataclasses.replace(memory, phase=TO_GOAL,
                                        h_min=math.inf, rotation=None),
                    Mode.MOTION_TRACKING, step_towards(pose, theta_o, p.d_n))
        return (dataclasses.replace(memory, d_followed=d_followed,
                                    rotation=rotation), mode, reference)

    def _best_endpoint(self, pose, ranges, goal, free):
        """(heading, heuristic, side): the direction to the best endpoint,
        d(x, O) + d(O, goal), and the side of the goal line it lies on
        (+1 left, -1 right)."""
        theta_o = object_angle(pose, goal)
        d_ro = distance_to_object(pose, goal)
        if free:
            return theta_o, d_ro, 1.0
        s = self._sonar
        reach = s.mount_radius + s.max_range
        best = (theta_o, math.inf, 1.0)
        for angle, r in zip(world_beam_angles(pose[2], s), ranges):
            if r < s.max_range:
                continue
            o = (pose[0] + reach * math.cos(angle),
                 pose[1] + reach * math.sin(angle))
            h = reach + math.dist(o, goal)
            if h < best[1]:
                side = 1.0 if wrap_angle(angle - theta_o) > 0.0 else -1.0
                best = (float(angle), h, side)
        if best[1] == math.inf:
            # Every cone has an echo: no endpoint in view.
            return theta_o, math.inf, 1.0
        return best

    def _nearest_echo(self, pose, ranges, goal) -> float:
        points = echo_points(pose, ranges, self._sonar)
        best = math.inf
        for (x, y), r in zip(points, ranges):
            if r < self._sonar.max_range:
                best = min(best, math.hypot(x - goal[0], y - goal[1]))
        return best
