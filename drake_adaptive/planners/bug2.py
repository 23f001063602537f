"""Bug2 (Lumelsky & Stepanov, "Path-planning strategies for a point
mobile automaton moving amidst unknown obstacles of arbitrary shape",
Algorithmica 2, 1987) behind the paper's ports, on any sensor ring."""

import dataclasses
import math

from drake_adaptive.mode import Mode
from drake_adaptive.planners._base import SonarPlanner, distance_to_object
from drake_adaptive.planners._follow import follow
from drake_adaptive.planners.paper import (
    LEFT_TURN, object_angle, ring_layout, step_towards)

TO_GOAL, FOLLOW, HALTED = "to_goal", "follow", "halted"

M_LINE_TOLERANCE = 0.02
"""A pose within this (m) of the m-line is on it: five motion steps d_n,
so a crossing at an angle is never stepped over."""

TOUR_BEGUN = 0.5
"""Once the robot has followed the obstacle farther than this (m) from the
hit point, its tour of the obstacle has begun: only then may it leave at
the m-line, and only then does a return to the hit point close the tour.
It must exceed ``HIT_RETURN`` (else the first steps after the hit would
close a tour) by more than the follower's sway about the boundary.
(``extended``'s ``HIT_DEPARTED``, 1.0 m, is another rule: how far a
robot must follow before its hit point is worth remembering.)"""
HIT_RETURN = 0.15
"""Back within this (m) of the hit point after ``TOUR_BEGUN`` is a full
tour of the obstacle: the goal is unreachable."""


@dataclasses.dataclass(frozen=True)
class Bug2Memory:
    mode: Mode = Mode.MOTION_TRACKING
    """The mode of the latest period (every planner's memory has it)."""
    goal: tuple = None
    """The goal (u_o, v_o) this memory is for; None before the first step
    (every planner's memory has it)."""
    phase: str = TO_GOAL
    start: tuple = None
    """The first pose seen: the m-line runs from here to the goal."""
    hit: tuple = None
    d_hit: float = math.inf
    departed: bool = False
    rotation: object = None


def blocked(ranges, *, params, sonar) -> bool:
    """A hit: an echo of the front sonars s3..s6 within d_s, or of s2/s7
    within d_s/2 (another ring's: those within ±30° and ±50°,
    ``paper.ring_layout``). Bug2 assumes contact sensing; here the hit is
    sensed at the safety distance so that the body never touches."""
    layout = ring_layout(sonar)
    return (any(ranges[i] < params.d_s for i in layout.front)
            or any(ranges[i] < 0.5 * params.d_s for i in layout.flank))


class Bug2Planner(SonarPlanner):
    """Bug2: go along the m-line (start to goal); on a hit, follow the
    obstacle in a fixed direction (the obstacle on the right) and leave it
    at the first point of the m-line nearer the goal than the hit point,
    the way to the goal free. Back at the hit point: the goal cannot be
    reached, and the robot halts.

    .. pydrake_system::

        name: Bug2Planner
        input_ports: [pose, ranges, goal]
        output_ports: [reference, mode]

    Ports, update and goal latch as ``SonarPlanner``. The start of the
    m-line is the first pose the planner sees. Following uses the paper's
    eq. (9) follower (see ``planners/_follow.py``). The leave point must be
    ``params.leave_margin`` nearer the goal than the hit point (Bug2's
    "closer than the hit point", with the paper planner's margin, so that
    the follower's sway about the m-line near the hit is no leave).

    What the eight-sonar ring costs it: Bug2 is complete for a point robot
    with contact sensing; here the hit is at d_s from the body, the sonars
    look only forward (±105°), and the follower loses convex corners
    between the 40° gaps of s1/s2 and s7/s8, so an obstacle can be lost and
    the tour of it cut short; a gap narrower than body + 2·d_s is a wall to
    it. A halted robot is judged ``stuck``.
    """

    T_R = LEFT_TURN
    """Bug2's fixed local direction: the obstacle kept on the right."""

    def initial_memory(self):
        return Bug2Memory()

    def step(self, memory, pose, ranges, goal):
        p, s = self._params, self._sonar
        here = (pose[0], pose[1])
        if memory.start is None:
            memory = dataclasses.replace(memory, start=here)
        d_ro = distance_to_object(pose, goal)
        if memory.phase == HALTED:
            return memory, Mode.MOTION_TRACKING, here
        to_goal = step_towards(pose, object_angle(pose, goal), p.d_n)
        if memory.phase == TO_GOAL:
            if not blocked(ranges, params=p, sonar=s):
                return memory, Mode.MOTION_TRACKING, to_goal
            memory = dataclasses.replace(
                memory, phase=FOLLOW, hit=here, d_hit=d_ro, departed=False,
                rotation=None)
        # Following the boundary.
        from_hit = math.dist(here, memory.hit)
        departed = memory.departed or from_hit > TOUR_BEGUN
        if memory.departed and from_hit < HIT_RETURN:
            return (dataclasses.replace(memory, phase=HALTED),
                    Mode.MOTION_TRACKING, here)
        if (departed and self._on_m_line(here, memory.start, goal)
                and d_ro < memory.d_hit - p.leave_margin
                and not blocked(ranges, params=p, sonar=s)):
            return (dataclasses.replace(memory, phase=TO_GOAL),
                    Mode.MOTION_TRACKING, to_goal)
        mode, reference, rotation = follow(
            pose, ranges, self.T_R, memory.rotation, params=p, sonar=s)
        if rotation is not None and rotation.turned >= 2.0 * math.pi:
            # Nothing anywhere within d_e: no obstacle to follow.
            return (dataclasses.replace(memory, phase=TO_GOAL, rotation=None),
                    Mode.MOTION_TRACKING, to_goal)
        return (dataclasses.replace(memory, departed=departed,
                                    rotation=rotation), mode, reference)

    @staticmethod
    def _on_m_line(here, start, goal) -> bool:
        du, dv = goal[0] - start[0], goal[1] - start[1]
        # start != goal: a step runs only while the goal is not reached.
        length = math.hypot(du, dv)
        offset = (du * (here[1] - start[1]) - dv * (here[0] - start[0]))
        return abs(offset) / length <= M_LINE_TOLERANCE
