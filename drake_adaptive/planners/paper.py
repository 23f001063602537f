"""The adaptive path planner of Wai & Liu, section III, as a Drake system.

Every rule of the paper is a small function here, cited by equation (eq. 3,
d_ro, and the goal-reached latch are the shell's, in ``_base.py``, as every
planner shares them), and :func:`plan_step` strings them together as the main
flow chart (Fig. 2) does.
The figures of the flow charts are lost; the choices made where the text is
silent are marked **Choice** below and in ``docs/design.md``.

Frames and signs: the world is CCW-positive, θ is the heading of the robot.
The paper's sonar angles θ_si are clockwise-positive (s1 = -90° looks left),
so the beam of sensor i points at θ - θ_si.

**Choice (eq. 7, ties).** Eq. (7) defines t_r only for a strict inequality.
On a tie (e.g. a wall met head-on, symmetric echoes) the robot turns right,
t_r = 1, which is what the prose of Fig. 8 reports for a robot meeting an
obstacle "at the direct front".

**Choice (t_r, once per obstacle).** t_r is decided by eq. (7) when the robot
enters obstacle avoidance from motion tracking and then kept (through
self-rotation too) until it returns to motion tracking. Re-deciding it at
every step made the robot chatter between left and right in concave corners.

**Choice (eq. 8).** θ_g = atan2(l, d_si - d_s) in (0, π): 90° at the safety
distance, less when farther (steer towards the obstacle), more when closer
(steer away). tan⁻¹ of the ratio would flip sign inside d_s.

**Choice (eq. 9, which sensor, which sign).** θ_g enters with + for a left
turn (t_r = 0: the obstacle is kept on the right) and with - for a right turn
(t_r = 1: kept on the left); then θ_f is the beam direction θ - θ_si turned
by θ_g away from the obstacle. The "left-turn and right-turn areas" of
Fig. 4(b) are read as the sonars that steer each turn (``TURN_AREAS``), and
"the first detection" as the echo of the area that constrains the turn most
(see :func:`avoidance_heading`). The turn is bounded by ``max_turn_deg``.

**Choice (situation 1).** d_ro at most the running minimum of all earlier
d_ro (plus ``situation_tolerance``); the minimum is kept over the whole run.
Leaving avoidance also needs d_ro ``leave_margin`` below its value where the
avoidance began.

**Choice (robot state selection, r_s).** An object within ``OBJECT_AHEAD``
of the heading is on neither side (r_s = 1). In motion tracking an echo "at
the direct front" (:func:`in_the_way`) starts avoidance, any other echo goes
to r_s; in avoidance the robot leaves in situation 1 with the margin, with
nothing in the way, when r_s = 1 for the kept t_r. With no echo in the turn
area the obstacle is lost: tracking if the robot may leave, else
self-rotation (section III-C).

**Choice (squeezed, and echoes beyond the object).** A near echo outside
the turn area can take over eq. (9) (see :func:`avoidance_heading`), and
echoes farther than the object are dropped (see
:func:`beyond_object_dropped`).

**Choice (self-rotation that finds nothing).** A self-rotation that turns a
full circle without an echo means no obstacle is within d_e in any
direction: the robot returns to motion tracking.

``docs/design.md`` gives the reasons and the measurements behind each.
"""

import dataclasses
import functools
import math

from drake_adaptive.mode import Mode
from drake_adaptive.params import (
    PlannerParams, SonarParams, sonar_count_problems, wrap_angle)
from drake_adaptive.planners._base import (
    SonarPlanner, clean_ranges, distance_to_object)
from drake_adaptive.systems.beams import angles_key, body_beam_angle

LEFT_TURN = 0
"""t_r = 0: the obstacle is on the right; the robot turns left (eq. 7)."""
RIGHT_TURN = 1
"""t_r = 1: the obstacle is on the left; the robot turns right (eq. 7)."""


def object_angle(pose, goal) -> float:
    """θ_o, eq. (4), with the quadrant kept (atan2)."""
    return math.atan2(goal[1] - pose[1], goal[0] - pose[0])


def step_towards(pose, angle: float, d_n: float) -> tuple[float, float]:
    """The desired position d_n from the robot along ``angle``: eq. (5) with
    θ_o, eq. (10) with θ_f."""
    return (pose[0] + d_n * math.cos(angle), pose[1] + d_n * math.sin(angle))


def heading_error(theta: float, theta_o: float) -> float:
    """θ_e = θ - θ_o, eq. (6), wrapped to [-π, π). Negative: the object is to
    the robot's left."""
    return wrap_angle(theta - theta_o)


def intensities(ranges, max_range: float) -> list[float]:
    """d_mi = d_e - d_si (section III), 0 where nothing is within d_e."""
    return [max_range - min(max(r, 0.0), max_range) for r in ranges]


TIE_TOLERANCE = 1e-6
"""Sums of intensities (m) closer than this count as equal in eq. (7), so
that a symmetric echo is a tie whatever the rounding of the pose."""


@dataclasses.dataclass(frozen=True)
class RingLayout:
    """Which sensors each rule of the paper reads, by their angles, so
    that the rules written for the eight sonars read any ring
    (:func:`ring_layout`). Index tuples, in ring order."""

    left: tuple
    """eq. (7)'s s1..s4: the sensors of the paper's span looking left."""
    right: tuple
    """eq. (7)'s s5..s8."""
    areas: dict
    """The turn areas of Fig. 4(b), by t_r (:data:`TURN_AREAS`)."""
    front: tuple
    """"At the direct front" (:func:`in_the_way`): s3..s6."""
    flank: tuple
    """s2, s7: in the way only within d_s."""
    span: tuple
    """Every sensor of the paper's span (eq. 9 reads these)."""


SPAN_DEG = 90.0
"""The paper's ring spans ±90° (s1, s8). **Choice (another ring).** The
rules of eqs. (7)-(9) read only the sensors within this span, as the
paper's do: a sensor behind it (a rear array, a laser's last 45° each
side) sees what the robot has passed, and eq. (9) would steer towards
it. Those sensors still feed ``extended``'s map and stopping rule."""
FRONT_DEG = 10.0
"""The front pair s4, s5 (±10°) is in both turn areas."""
WAY_DEG = 30.0
"""s3..s6 (±30°, ±10°): any echo there is "at the direct front"."""
FLANK_DEG = 50.0
"""s2, s7 (±50°): an echo there nearer than d_s is in the way."""


_PAPER_SONAR = SonarParams()


@functools.lru_cache(maxsize=16)
def _layout(angles_deg: tuple) -> RingLayout:
    span = tuple(i for i, a in enumerate(angles_deg) if abs(a) <= SPAN_DEG)
    return RingLayout(
        left=tuple(i for i in span if angles_deg[i] < 0.0),
        right=tuple(i for i in span if angles_deg[i] > 0.0),
        areas={LEFT_TURN: tuple(i for i in span
                                if angles_deg[i] >= -FRONT_DEG),
               RIGHT_TURN: tuple(i for i in span
                                 if angles_deg[i] <= FRONT_DEG)},
        front=tuple(i for i in span if abs(angles_deg[i]) <= WAY_DEG),
        flank=tuple(i for i in span
                    if WAY_DEG < abs(angles_deg[i]) <= FLANK_DEG),
        span=span)


def ring_layout(sonar: SonarParams = None) -> RingLayout:
    """The :class:`RingLayout` of ``sonar``'s ring (None: the paper's).
    For the paper's eight sonars it is exactly the paper's: s1..s4 /
    s5..s8, the turn areas s4..s8 and s1..s5, the front s3..s6 and the
    flank s2, s7 (``tests/test_planners.py`` pins it). A sensor at 0° is
    on neither side of eq. (7)."""
    return _layout(angles_key(sonar or _PAPER_SONAR))


def turn_command(d_m, layout: RingLayout = None) -> int:
    """t_r of eq. (7): LEFT_TURN (0) when the right sonars s5..s8 see more
    than the left ones s1..s4, else RIGHT_TURN (1, also on a tie).
    ``layout``: another ring's sides (:func:`ring_layout`)."""
    if layout is None:
        left, right = sum(d_m[:4]), sum(d_m[4:])
    else:
        left = sum(d_m[i] for i in layout.left)
        right = sum(d_m[i] for i in layout.right)
    return LEFT_TURN if left < right - TIE_TOLERANCE else RIGHT_TURN


def avoidance_angle(d_si: float, d_s: float, l: float) -> float:
    """θ_g of eq. (8), read as atan2(l, d_si - d_s), in (0, π)."""
    return math.atan2(l, d_si - d_s)


TURN_AREAS = {LEFT_TURN: range(3, 8), RIGHT_TURN: range(0, 5)}
"""The "left-turn and right-turn areas" of Fig. 4(b): the sonars whose
echoes steer each turn, as 0-based indices. A left turn keeps the obstacle on
the right and listens to s4..s8; a right turn to s1..s5. Both include the
front pair s4, s5 so that an obstacle met head-on steers either turn.
Another ring's: :func:`ring_layout` (the right side, or the left, and
the sensors within ``FRONT_DEG`` of ahead)."""


def area_has_echo(ranges, t_r: int, max_range: float,
                  layout: RingLayout = None) -> bool:
    """Whether any sonar of t_r's turn area has an echo."""
    area = TURN_AREAS[t_r] if layout is None else layout.areas[t_r]
    return any(ranges[i] < max_range for i in area)


def avoidance_heading(theta: float, ranges, t_r: int, *,
                      params: PlannerParams, sonar: SonarParams) -> float:
    """θ_f of eq. (9) for the turn direction ``t_r``.

    Each sonar i of the turn area with an echo proposes θ - θ_si ± θ_g(d_si)
    (+ for a left turn, - for a right turn); the most constraining proposal
    is taken (see the module's notes). With no echo in the area, θ_f = θ.

    **Choice (the other side).** An echo outside the turn area that is
    nearer than d_s, and nearer than every echo of the area, steers instead,
    with eq. (9)'s other sign: the robot is squeezed, and the nearer side
    must be kept off first. Without this a robot following an obstacle on
    its right ignored one closing in on its left (a graze in a random world
    with sensor noise, seed 187)."""
    d_e, d_s = sonar.max_range, params.d_s
    bound = math.radians(params.max_turn_deg)
    sign = 1.0 if t_r == LEFT_TURN else -1.0
    layout = ring_layout(sonar)
    area = layout.areas[t_r]
    best, nearest = None, math.inf
    squeeze, squeeze_nearest = None, math.inf
    for i in layout.span:
        d_si = ranges[i]
        if not d_si < d_e:
            continue
        beam = body_beam_angle(sonar.angles_deg[i])
        theta_g = avoidance_angle(d_si, d_s, params.l)
        if i in area:
            turn = beam + sign * theta_g
            nearest = min(nearest, d_si)
            if best is None or sign * turn > sign * best:
                best = turn
        elif d_si < d_s:
            turn = beam - sign * theta_g
            squeeze_nearest = min(squeeze_nearest, d_si)
            if squeeze is None or sign * turn < sign * squeeze:
                squeeze = turn
    if squeeze is not None and squeeze_nearest < nearest:
        best = squeeze
    if best is None:
        best = 0.0
    return theta + min(max(best, -bound), bound)


def in_the_way(ranges, *, params: PlannerParams, sonar: SonarParams) -> bool:
    """Whether an echo seen while tracking is "at the direct front" (Fig. 9
    prose): any echo of s3..s6 (±10°, ±30°), or an echo of s2/s7 (±50°)
    nearer than d_s. Other echoes go to robot state selection.

    **Choice.** Section III-D applies robot state selection when only the
    side sonars see the obstacle (Σ_{i=2..7} d_mi = 0); that is kept for
    leaving obstacle avoidance. For entering it from motion tracking the
    text says only "until the robot detects an obstacle" and, in the Fig. 9
    prose, "an obstacle at the direct front". Reading every s2/s7 echo as
    "in front" made the robot chatter between the two modes at each step
    while leaving an obstacle: the 50° sonar still sees the obstacle being
    left while the robot turns towards the object, away from it."""
    d_e, d_s = sonar.max_range, params.d_s
    layout = ring_layout(sonar)
    front = any(ranges[i] < d_e for i in layout.front)
    flank = any(ranges[i] < d_s for i in layout.flank)
    return front or flank


OBJECT_AHEAD = math.radians(10.0)
"""|θ_e| within which the object counts as straight ahead (the bearing of
the front sonar pair s4, s5)."""


def robot_state(t_r: int, theta_e: float) -> int:
    """r_s of section III-D: 1 when the obstacle and the object lie on
    different sides of the robot, 0 when on the same side.

    t_r = 0 puts the obstacle on the right, t_r = 1 on the left; θ_e < 0 puts
    the object on the left, otherwise on the right.

    **Choice.** An object within ``OBJECT_AHEAD`` of the heading is on
    neither side, so r_s = 1: in motion tracking θ_e hovers about 0, and the
    paper's "otherwise right" made r_s flip with the rounding of θ_e."""
    if abs(theta_e) <= OBJECT_AHEAD:
        return 1
    object_on_left = theta_e < 0.0
    obstacle_on_left = t_r == RIGHT_TURN
    return 1 if object_on_left != obstacle_on_left else 0


def self_rotation_mode(t_r: int) -> Mode:
    """Section III-C: clockwise after a left turn (t_r = 0) to find the
    obstacle on the right again, counterclockwise after a right turn."""
    return Mode.SELF_ROTATION_CW if t_r == LEFT_TURN else (
        Mode.SELF_ROTATION_CCW)


@dataclasses.dataclass
class PlannerMemory:
    """What the planner remembers between steps (its Drake state)."""

    mode: Mode = Mode.MOTION_TRACKING
    """The mode of the latest period (every planner's memory has it)."""
    goal: tuple = None
    """The goal (u_o, v_o) this memory is for; None before the first step
    (every planner's memory has it)."""
    t_r: int = RIGHT_TURN
    d_min: float = math.inf
    """Running minimum of d_ro over all earlier steps."""
    rotated: float = 0.0
    """Angle turned (rad) since self-rotation began."""
    last_theta: float = 0.0
    d_hit: float = math.inf
    """d_ro when the present obstacle avoidance began (from tracking)."""

    def __deepcopy__(self, memo):
        # Drake copies the memory (abstract state) twice per step, into the
        # update's scratch state and back; copy.deepcopy's generic walk took
        # 18 us each, a third of the paper planner's step. Every field is
        # an immutable value (a Mode, numbers): copying the fields is a
        # deep copy (1 us).
        new = object.__new__(type(self))
        new.__dict__.update(self.__dict__)
        return new


def beyond_object_dropped(ranges, d_ro: float, max_range: float
                          ) -> list[float]:
    """The readings with every echo farther than the object read as no echo.

    **Choice.** An obstacle farther from the robot than the object is cannot
    stand between them, which is what makes r_s = 1 a reason to track
    (section III-D). Without this a robot whose object lies within d_e (plus
    the body) of a wall kept avoiding the wall at d_s and never came within
    the goal tolerance: on 1,000 random worlds, 67 of the 97 runs judged
    ``stuck`` had come within 0.5 m of their object. A reading is compared
    with d_ro as it is, from the body edge: the obstacle then lies at least
    the body radius beyond the object."""
    return [r if r <= d_ro else max_range for r in ranges]


def plan_step(memory: PlannerMemory, pose, ranges, goal, *,
              params: PlannerParams, sonar: SonarParams
              ) -> tuple[PlannerMemory, tuple[float, float]]:
    """One period of the main flow chart (Fig. 2).

    Returns the new memory (its ``mode`` is the mode for this period) and
    the reference position [u_d, v_d]. ``ranges`` may hold any floats
    (see :func:`clean_ranges`)."""
    return _flow_chart(memory, pose, clean_ranges(ranges, sonar.max_range),
                       goal, params=params, sonar=sonar)


def _flow_chart(memory: PlannerMemory, pose, ranges, goal, *,
                params: PlannerParams, sonar: SonarParams
                ) -> tuple[PlannerMemory, tuple[float, float]]:
    """:func:`plan_step` for ``ranges`` already in [0, d_e]."""
    u, v, theta = float(pose[0]), float(pose[1]), float(pose[2])
    pose = (u, v, theta)
    here = (u, v)
    layout = ring_layout(sonar)
    d_ro = distance_to_object(pose, goal)
    new = PlannerMemory(mode=memory.mode, t_r=memory.t_r,
                        d_min=memory.d_min, rotated=memory.rotated,
                        last_theta=theta, d_hit=memory.d_hit)
    if memory.mode == Mode.GOAL_REACHED or d_ro <= params.goal_tolerance:
        new.mode = Mode.GOAL_REACHED
        return new, here
    situation_1 = d_ro <= memory.d_min + params.situation_tolerance
    new.d_min = min(memory.d_min, d_ro)
    seen = ranges
    ranges = beyond_object_dropped(ranges, d_ro, sonar.max_range)
    if min(seen) < sonar.max_range <= min(ranges):
        # Everything the sonars see lies beyond the object: nothing is
        # between them (section III-D's reason for r_s = 1).
        theta_o = object_angle(pose, goal)
        new.mode = Mode.MOTION_TRACKING
        return new, step_towards(pose, theta_o, params.d_n)
    # Some d_mi > 0 (section III): some reading is below d_e.
    echo = min(ranges) < sonar.max_range
    theta_o = object_angle(pose, goal)
    theta_e = heading_error(theta, theta_o)

    def track():
        new.mode = Mode.MOTION_TRACKING
        return new, step_towards(pose, theta_o, params.d_n)

    def avoid(t_r):
        if memory.mode == Mode.MOTION_TRACKING:
            new.d_hit = d_ro
        new.mode = Mode.OBSTACLE_AVOIDANCE
        new.t_r = t_r
        theta_f = avoidance_heading(theta, ranges, t_r, params=params,
                                    sonar=sonar)
        return new, step_towards(pose, theta_f, params.d_n)

    def rotate():
        new.mode = self_rotation_mode(memory.t_r)
        new.rotated = 0.0
        return new, here

    if memory.mode.is_self_rotation:
        if area_has_echo(ranges, memory.t_r, sonar.max_range, layout):
            return avoid(memory.t_r)
        new.rotated = memory.rotated + abs(wrap_angle(
            theta - memory.last_theta))
        if new.rotated >= 2.0 * math.pi:
            return track()
        return new, here

    if memory.mode == Mode.MOTION_TRACKING:
        if not echo:
            return track()
        t_r = turn_command(intensities(ranges, sonar.max_range), layout)
        if not in_the_way(ranges, params=params, sonar=sonar) and (
                robot_state(t_r, theta_e) == 1):
            return track()
        return avoid(t_r)

    # Obstacle avoidance. The obstacle being avoided is the one in t_r's
    # turn area; echoes only on the other side are not it.
    may_leave = situation_1 and d_ro <= memory.d_hit - params.leave_margin
    way_clear = not in_the_way(ranges, params=params, sonar=sonar)
    if not area_has_echo(ranges, memory.t_r, sonar.max_range, layout):
        if may_leave and way_clear:
            return track()
        return rotate()
    if may_leave and way_clear and robot_state(memory.t_r, theta_e) == 1:
        return track()
    return avoid(memory.t_r)


class AdaptivePathPlanner(SonarPlanner):
    """The adaptive path-planning scheme of Wai & Liu (section III).

    .. pydrake_system::

        name: AdaptivePathPlanner
        input_ports: [pose, ranges, goal]
        output_ports: [reference, mode]

    Ports, update, goal-reached latch and moving goal as
    :class:`~drake_adaptive.planners._base.SonarPlanner`. Each period is
    one pass of the main flow chart (:func:`plan_step`): the reference is
    d_n from the robot (eqs. 5 and 10), the present position during
    self-rotation. The memory (:class:`PlannerMemory`) holds the mode, t_r,
    the running minimum of d_ro, d_ro at the hit and the self-rotation
    progress.

    Its rules name the paper's eight sonars (eq. 7's s1..s4 / s5..s8, the
    turn areas of Fig. 4b, "the direct front"): it refuses another ring
    (:meth:`ring_problems`), and its ``ranges`` port is 8 wide.
    """

    @classmethod
    def ring_problems(cls, sonar: SonarParams, prefix: str = "sonar"):
        return sonar_count_problems(sonar, prefix)

    def initial_memory(self) -> PlannerMemory:
        return PlannerMemory()

    def step(self, memory, pose, ranges, goal):
        # The shell has cleaned the ranges (cleaning again cost 7 us).
        memory, reference = _flow_chart(memory, pose, ranges, goal,
                                        params=self._params,
                                        sonar=self._sonar)
        return memory, memory.mode, reference
