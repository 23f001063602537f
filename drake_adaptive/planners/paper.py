"""The adaptive path planner of Wai & Liu, section III, as a Drake system.

Every rule of the paper is a small function here, cited by equation, and
:func:`plan_step` strings them together as the main flow chart (Fig. 2) does.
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
import math

from pydrake.systems.framework import EventStatus, LeafSystem

from drake_adaptive.mode import Mode
from drake_adaptive.params import (
    PlannerParams, SonarParams, frozen_copy, raise_problems,
    safety_distance_problems, sonar_count_problems, wrap_angle)
from drake_adaptive.systems.beams import body_beam_angle

LEFT_TURN = 0
"""t_r = 0: the obstacle is on the right; the robot turns left (eq. 7)."""
RIGHT_TURN = 1
"""t_r = 1: the obstacle is on the left; the robot turns right (eq. 7)."""


def distance_to_object(pose, goal) -> float:
    """d_ro, eq. (3)."""
    return math.hypot(pose[0] - goal[0], pose[1] - goal[1])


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


def turn_command(d_m) -> int:
    """t_r of eq. (7): LEFT_TURN (0) when the right sonars s5..s8 see more
    than the left ones s1..s4, else RIGHT_TURN (1, also on a tie)."""
    left, right = sum(d_m[:4]), sum(d_m[4:])
    return LEFT_TURN if left < right - TIE_TOLERANCE else RIGHT_TURN


def avoidance_angle(d_si: float, d_s: float, l: float) -> float:
    """θ_g of eq. (8), read as atan2(l, d_si - d_s), in (0, π)."""
    return math.atan2(l, d_si - d_s)


TURN_AREAS = {LEFT_TURN: range(3, 8), RIGHT_TURN: range(0, 5)}
"""The "left-turn and right-turn areas" of Fig. 4(b): the sonars whose
echoes steer each turn, as 0-based indices. A left turn keeps the obstacle on
the right and listens to s4..s8; a right turn to s1..s5. Both include the
front pair s4, s5 so that an obstacle met head-on steers either turn."""


def area_has_echo(ranges, t_r: int, max_range: float) -> bool:
    """Whether any sonar of t_r's turn area has an echo."""
    return any(ranges[i] < max_range for i in TURN_AREAS[t_r])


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
    area = TURN_AREAS[t_r]
    best, nearest = None, math.inf
    squeeze, squeeze_nearest = None, math.inf
    for i, d_si in enumerate(ranges):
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
    front = any(r < d_e for r in ranges[2:6])
    flank = ranges[1] < d_s or ranges[6] < d_s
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
    t_r: int = RIGHT_TURN
    d_min: float = math.inf
    """Running minimum of d_ro over all earlier steps."""
    rotated: float = 0.0
    """Angle turned (rad) since self-rotation began."""
    last_theta: float = 0.0
    d_hit: float = math.inf
    """d_ro when the present obstacle avoidance began (from tracking)."""


def memory_for_new_goal(memory: PlannerMemory) -> PlannerMemory:
    """The memory with which the planner starts afresh when its goal moves:
    everything it learnt about the old goal (running minimum d_min, d_hit,
    t_r, self-rotation progress, the goal-reached latch) forgotten; only the
    last heading is kept."""
    return PlannerMemory(last_theta=memory.last_theta)


def goal_moved(goal, anchor, tolerance: float) -> bool:
    """Whether ``goal`` lies farther than ``tolerance`` from ``anchor``, the
    goal the present memory was built for; always when ``anchor`` is NaN
    (no goal yet, before the first step)."""
    return not math.hypot(goal[0] - anchor[0],
                          goal[1] - anchor[1]) <= tolerance


def clean_ranges(ranges, max_range: float) -> list[float]:
    """Sonar readings as the rules expect them, each in [0, d_e].

    **Choice (bad readings).** A reading that is NaN tells nothing: it counts
    as no echo (d_e), as a sonar that hears nothing reports. A negative one
    (-inf included) is clamped to 0, an echo at the body edge: the obstacle
    is as near as can be. One beyond d_e (+inf included) is clamped to d_e,
    no echo. The rules downstream then see only readings a sonar can give,
    and every output stays finite."""
    return [max_range if r != r else min(max(r, 0.0), max_range)
            for r in map(float, ranges)]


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
    the reference position [u_d, v_d]."""
    u, v, theta = float(pose[0]), float(pose[1]), float(pose[2])
    pose = (u, v, theta)
    ranges = clean_ranges(ranges, sonar.max_range)
    here = (u, v)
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
        if area_has_echo(ranges, memory.t_r, sonar.max_range):
            return avoid(memory.t_r)
        new.rotated = memory.rotated + abs(wrap_angle(
            theta - memory.last_theta))
        if new.rotated >= 2.0 * math.pi:
            return track()
        return new, here

    if memory.mode == Mode.MOTION_TRACKING:
        if not echo:
            return track()
        t_r = turn_command(intensities(ranges, sonar.max_range))
        if not in_the_way(ranges, params=params, sonar=sonar) and (
                robot_state(t_r, theta_e) == 1):
            return track()
        return avoid(t_r)

    # Obstacle avoidance. The obstacle being avoided is the one in t_r's
    # turn area; echoes only on the other side are not it.
    may_leave = situation_1 and d_ro <= memory.d_hit - params.leave_margin
    way_clear = not in_the_way(ranges, params=params, sonar=sonar)
    if not area_has_echo(ranges, memory.t_r, sonar.max_range):
        if may_leave and way_clear:
            return track()
        return rotate()
    if may_leave and way_clear and robot_state(memory.t_r, theta_e) == 1:
        return track()
    return avoid(memory.t_r)


_MODES = tuple(Mode)

BAD_INPUT_PREFIX = "planner: "
"""Starts the message with which the planner stops a run on an input it
cannot use (a pose or goal that is not finite)."""


class AdaptivePathPlanner(LeafSystem):
    """The adaptive path-planning scheme of Wai & Liu (section III).

    .. pydrake_system::

        name: AdaptivePathPlanner
        input_ports:
        - pose
        - ranges
        - goal
        output_ports:
        - reference
        - mode

    - ``pose`` [u, v, θ] (m, m, rad): the robot's estimate of its own pose
      (odometry), world frame, θ CCW.
    - ``ranges`` [d_s1 .. d_s8] (m): sonar readings in the paper's order,
      each in [0, d_e]; d_e means no echo. Readings outside are clamped
      into [0, d_e] and NaN counts as no echo (see :func:`clean_ranges`).
    - ``goal`` [u_o, v_o] (m): the object position.
    - ``reference`` [u_d, v_d] (m): the next desired position, d_n from the
      robot (eqs. 5 and 10); the present position during self-rotation and
      once the goal is reached.
    - ``mode`` [m]: the integer value of :class:`Mode` for this period.

    The planner updates once per ``params.dt`` with an unrestricted update
    (so that systems updating at the same instant with discrete updates, such
    as the controller, already see this period's reference), reading its
    inputs as they stand at that instant. Its state holds the reference, the
    mode, t_r, the running minimum of d_ro, and the self-rotation progress.
    It never sees the obstacle map: only its ports. A ``pose`` or ``goal``
    that is not finite stops the run (the update returns
    ``EventStatus.ReachedTermination``) with the state, and so the
    outputs, left as they were.

    The same step is declared as a forced unrestricted update, so a test
    can step the planner alone: fix its inputs, then
    ``planner.ExecuteForcedEvents(context)`` (or
    ``CalcForcedUnrestrictedUpdate(context, state)`` to compute the step
    without applying it).

    **Choice (a moving goal).** The state also holds the goal the memory
    was built for. When ``goal`` moves farther than
    ``params.goal_change_tolerance`` from it, the planner starts afresh for
    the new goal (:func:`memory_for_new_goal`): the old goal's running
    minimum would otherwise block situation 1 for ever, and the
    goal-reached latch would keep the robot standing. Smaller moves keep
    the memory, while every step heads for the goal as it is.

    The parameters are checked (``ValueError`` naming the field) and copied
    at construction; ``params`` and ``sonar`` hand out copies.
    """

    def __init__(self, *, params: PlannerParams = None,
                 sonar: SonarParams = None):
        super().__init__()
        params = frozen_copy(params or PlannerParams())
        sonar = frozen_copy(sonar or SonarParams())
        # The rules name the sensors (eq. 7's s1..s4 / s5..s8, the turn
        # areas, "the direct front"): they are defined for eight.
        raise_problems(sonar_count_problems(sonar),
                       "AdaptivePathPlanner needs the paper's eight sonars")
        raise_problems(params.problems() + sonar.problems()
                       + safety_distance_problems(params, sonar),
                       "AdaptivePathPlanner")
        self._params, self._sonar = params, sonar
        self._goal_change_tolerance = params.goal_change_tolerance
        count = len(sonar.angles_deg)
        self._pose_input = self.DeclareVectorInputPort("pose", 3)
        self._ranges_input = self.DeclareVectorInputPort("ranges", count)
        self._goal_input = self.DeclareVectorInputPort("goal", 2)
        self._reference_state = self.DeclareDiscreteState(2)
        self._mode_state = self.DeclareDiscreteState(
            [float(Mode.MOTION_TRACKING)])
        default = PlannerMemory()
        # PlannerMemory's numbers, then the goal they were built for (NaN
        # until the first step).
        self._memory_state = self.DeclareDiscreteState(
            [default.t_r, default.d_min, default.rotated, default.last_theta,
             default.d_hit, math.nan, math.nan])
        self._reference_output = self.DeclareStateOutputPort(
            "reference", self._reference_state)
        self._mode_output = self.DeclareStateOutputPort(
            "mode", self._mode_state)
        self.DeclarePeriodicUnrestrictedUpdateEvent(
            period_sec=params.dt, offset_sec=0.0, update=self._update)
        self.DeclareForcedUnrestrictedUpdateEvent(self._update)

    @property
    def params(self) -> PlannerParams:
        """A copy of the planner's parameters."""
        return frozen_copy(self._params)

    @property
    def sonar(self) -> SonarParams:
        """A copy of the sonar parameters the planner reads ranges with."""
        return frozen_copy(self._sonar)

    def get_pose_input_port(self):
        return self._pose_input

    def get_ranges_input_port(self):
        return self._ranges_input

    def get_goal_input_port(self):
        return self._goal_input

    def get_reference_output_port(self):
        return self._reference_output

    def get_mode_output_port(self):
        return self._mode_output

    def memory(self, context) -> PlannerMemory:
        """The planner's memory as stored in this system's ``context``."""
        return self._memory_and_goal(context)[0]

    def memory_goal(self, context) -> tuple[float, float]:
        """The goal the memory in ``context`` was built for (NaN before the
        first step)."""
        return self._memory_and_goal(context)[1]

    def _memory_and_goal(self, context):
        mode = context.get_discrete_state(self._mode_state).get_value()[0]
        t_r, d_min, rotated, last_theta, d_hit, u_o, v_o = (
            context.get_discrete_state(self._memory_state).get_value()
            .tolist())
        return PlannerMemory(mode=_MODES[int(mode)], t_r=int(t_r),
                             d_min=d_min, rotated=rotated,
                             last_theta=last_theta, d_hit=d_hit), (u_o, v_o)

    def _update(self, context, state):
        pose = self._pose_input.Eval(context).tolist()
        goal = self._goal_input.Eval(context).tolist()
        if not all(map(math.isfinite, pose + goal)):
            # No rule can place a reference from an unknown pose (or
            # towards an unknown object). The state (last reference and
            # mode) is kept, so the outputs stay finite, and the run stops
            # with the reason; ``simulate`` reports it as outcome "fault".
            port = "pose" if not all(map(math.isfinite, pose)) else "goal"
            values = pose if port == "pose" else goal
            return EventStatus.ReachedTermination(
                self, f"{BAD_INPUT_PREFIX}{port} input is not finite: "
                f"{values}")
        memory, anchor = self._memory_and_goal(context)
        if goal_moved(goal, anchor, self._goal_change_tolerance):
            if anchor[0] == anchor[0]:  # not NaN: a goal was set before
                memory = memory_for_new_goal(memory)
            anchor = goal
        memory, reference = plan_step(
            memory, pose, self._ranges_input.Eval(context).tolist(), goal,
            params=self._params, sonar=self._sonar)
        discrete = state.get_mutable_discrete_state()
        discrete.set_value(self._reference_state, reference)
        discrete.set_value(self._mode_state, (float(memory.mode),))
        discrete.set_value(self._memory_state, (
            memory.t_r, memory.d_min, memory.rotated, memory.last_theta,
            memory.d_hit, anchor[0], anchor[1]))
        return EventStatus.Succeeded()
