"""The paper's scheme carried beyond where its rules fail.

Every step is the paper's :func:`~drake_adaptive.planners.paper.plan_step`,
unchanged, with four reactive additions around it, each behind its own
switch in :class:`~drake_adaptive.params.PlannerParams` (``adaptive_d_s``,
``tangent_leave``, ``reverse_after``, ``hit_memory``) so that its effect is
measured alone, two more that were measured and are off by default
(``goal_side``, ``squeeze_guard``), a map of where echoes were seen
that steers the reactive rules by a path (``echo_map``,
:mod:`~drake_adaptive.planners._echo_map`), and a speed rule that paces
every step by the robot's v_max, a_max and body (``speed_rule``,
:func:`paced_step`).
The measurements that justify each are in the notes beside its code and in
the planners' report (``docs/planners.md``).
"""

import dataclasses
import functools
import math

import numpy as np

from drake_adaptive.mode import Mode
from drake_adaptive.planners._base import SonarPlanner
from drake_adaptive.planners.paper import (
    LEFT_TURN, RIGHT_TURN, PlannerMemory, area_has_echo, avoidance_heading,
    beyond_object_dropped, clean_ranges, distance_to_object, in_the_way,
    SPAN_DEG, object_angle, plan_step, ring_layout, step_towards)
from drake_adaptive.params import (
    EXTENDED_A_MAX, PlannerParams, RobotParams, SonarParams, copied_property,
    raise_problems, wrap_angle)
from drake_adaptive.planners._echo_map import (
    CELL, EchoMap, Plan, box_reach, carrot, plan_path)
from drake_adaptive.planners import _room
from drake_adaptive.planners._follow import beam_covering
from drake_adaptive.planners.tangent_bug import free_way
from drake_adaptive.systems.beams import (
    angles_key, body_beam_angles, echo_points)

@dataclasses.dataclass(frozen=True)
class ExtendedMemory:
    mode: Mode = Mode.MOTION_TRACKING
    """The mode of the latest period (every planner's memory has it)."""
    goal: tuple = None
    """The goal (u_o, v_o) this memory is for; None before the first step
    (every planner's memory has it)."""
    paper: PlannerMemory = dataclasses.field(default_factory=PlannerMemory)
    """The paper's memory, as plan_step keeps it (never mutated once
    stored: a step replaces it, never assigns into it)."""
    hits: tuple = ()
    """Remembered hit points (u, v, t_r): toured from at least
    ``hit_departed``."""
    hit: tuple = None
    """(u, v) where the present avoidance began; None while tracking."""
    departed: bool = False
    d_followed: float = math.inf
    """TangentBug's d_followed: the least distance to the object of any
    echo point seen on the present boundary."""
    d_hit: float = math.inf
    """d_ro where the present avoidance began."""
    reversed: bool = False
    """Whether the present avoidance has turned back (``reverse_after``)."""
    looking: bool = False
    """Turning in place towards the object to see whether the way is free
    (the TangentBug leave test needs a sonar facing the object)."""
    looked_at: tuple = None
    """(u, v) of the last look: the next one waits until the robot has
    moved ``look_spacing`` from it."""
    echoes: EchoMap = None
    """``echo_map``: every cell an echo has been seen in (None: off)."""
    plan: Plan = None
    """``echo_map``: the latest path to the object on that map, or None
    when the map leaves none (then the reactive rules alone steer)."""
    plan_age: int = None
    """Steps since ``plan`` was searched (None: never)."""
    followed: int = 0
    """``echo_map``: steps since the present avoidance began."""
    step: int = 0
    """``echo_map``: steps taken (the map's clock)."""
    speed: float = 0.0
    """``speed_rule``: the speed (m/s) the last reference asked for."""
    last_pose: tuple = None
    """``speed_rule``: the pose (u, v, θ) of the last step (the speed and
    turn rate the robot drives at are read from the two)."""

    def but(self, **changes) -> "ExtendedMemory":
        """This memory with ``changes``: ``dataclasses.replace`` without
        its per-call field walk (a step makes several, and the walk was a
        measurable part of a BARN run: docs/planners.md). The fields are plain values, none derived, so
        copying them and setting the changed ones is the same object
        replace builds."""
        unknown = changes.keys() - _MEMORY_FIELDS
        if unknown:
            raise TypeError(f"ExtendedMemory has no field {sorted(unknown)}")
        new = object.__new__(ExtendedMemory)
        new.__dict__.update(self.__dict__)
        new.__dict__.update(changes)
        return new


_MEMORY_FIELDS = frozenset(f.name for f in dataclasses.fields(ExtendedMemory))


def gap_safety_distance(ranges, params, sonar) -> float:
    """The adaptive safety distance: d_s where the robot has room, else
    half the free width across the robot, never below ``d_s_min``.

    The free width is measured from the echoes of the sonars beside the
    robot (s1-s3 on the left, s6-s8 on the right): their lateral distance
    from the body edge. With an obstacle on both sides, centring the body
    leaves (left + right)/2 on each side; eq. (8) at that d_s holds it
    there. With an obstacle on one side only, d_s as given.

    **Choice (another ring).** Only the sensors of the paper's ±90° span
    (``paper.SPAN_DEG``) measure the gap: one behind it (a rear array)
    sees what lies beside the robot's tail, and its echo's lateral
    offset less the mount radius is no gap the body is in (on ring16 it
    shrank d_s to d_s_min behind every obstacle passed)."""
    left = right = math.inf
    reach = sonar.mount_radius
    beside = math.radians(params.beside_deg)
    span = math.radians(SPAN_DEG) + 1e-9
    # Python floats, not the array's NumPy scalars (the same values):
    # this runs every step, where each NumPy scalar operation costs more.
    for angle, r in zip(body_beam_angles(sonar).tolist(), ranges):
        if r >= sonar.max_range or not beside <= abs(angle) <= span:
            continue
        y = (reach + r) * math.sin(angle)
        if y > 0.0:
            left = min(left, y - reach)
        else:
            right = min(right, -y - reach)
    if math.isinf(left) or math.isinf(right):
        return params.d_s
    if params.squeeze_guard and min(left, right) < params.d_s_min:
        # Closer than the margin on one side: this is no gap the body
        # passes with d_s_min to spare; the paper's d_s steers off it.
        # Off by default: the robot backs out of gaps it used to pass
        # (docs/planners.md, "Measured choices of the code").
        return params.d_s
    return min(params.d_s, max(params.d_s_min, 0.5 * (left + right)))


def goal_side_turn(pose, ranges, goal, sonar, *,
                   tie_deg: float = PlannerParams.goal_side_tie_deg):
    """t_r that goes round by the side of the free gap nearest the object.

    A beam without an echo (``ranges`` at d_e) is a free gap; the one whose
    direction is nearest the object's wins, and the robot turns to its
    side (a gap on the left is a left turn, t_r = 0). None when no beam is
    free or the nearest free beams of the two sides tie (offsets within
    ``tie_deg``)."""
    bearing = wrap_angle(object_angle(pose, goal) - pose[2])
    best = {LEFT_TURN: math.inf, RIGHT_TURN: math.inf}
    for angle, r in zip(body_beam_angles(sonar).tolist(), ranges):
        if r < sonar.max_range or angle == 0.0:
            continue
        side = LEFT_TURN if angle > 0.0 else RIGHT_TURN
        best[side] = min(best[side], abs(wrap_angle(angle - bearing)))
    left, right = best[LEFT_TURN], best[RIGHT_TURN]
    if math.isinf(min(left, right)) or abs(left - right) < math.radians(
            tie_deg):
        return None
    return LEFT_TURN if left < right else RIGHT_TURN


def way_is_clear(pose, ranges, aim, sonar, half_width) -> bool:
    """``echo_map``: whether no echo lies in the corridor of ``half_width``
    (m) from the robot towards ``aim`` (to ``aim`` and half_width beyond).

    A sonar does not tell where in its cone the echo was, so each reading
    counts at the two edges and the centre of its cone's arc.

    **Choice.** This, not the paper's "at the direct front"
    (:func:`in_the_way`: any echo of s3-s6) with the carrot's cone free
    (:func:`tangent_view`), decides when the robot may track the carrot:
    a gap is entered when the body fits the corridor, where the ±45° that
    s3-s6 cover see its edges; with the paper's test the robot looped at
    gap mouths (docs/planners.md, "Measured choices of the code")."""
    angle = object_angle(pose, aim)
    ux, uy = math.cos(angle), math.sin(angle)
    length = distance_to_object(pose, aim) + half_width
    half = math.radians(sonar.beam_width_deg) / 2.0
    theta, max_range, mount = pose[2], sonar.max_range, sonar.mount_radius
    cos, sin = math.cos, math.sin
    # world_beam_angles in Python floats (the same values): see
    # free_distance.
    for body_angle, r in zip(body_beam_angles(sonar).tolist(), ranges):
        if r >= max_range:
            continue
        beam = theta + body_angle
        reach = mount + r
        for a in (beam - half, beam, beam + half):
            fx, fy = reach * cos(a), reach * sin(a)
            along = fx * ux + fy * uy
            if 0.0 < along < length and abs(fx * uy - fy * ux) < half_width:
                return False
    return True


def path_side(pose, ranges, aim, sonar, *,
              deadband_deg: float = PlannerParams.side_deadband_deg):
    """t_r that goes round the nearest echo by the side of ``aim`` (the
    carrot): LEFT_TURN when it lies counterclockwise of the echo's
    direction (the obstacle then stays on the right). None without an
    echo or within ``deadband_deg`` of ahead of or behind it. The echo is
    the nearest of the paper's ±90° span (``paper.ring_layout``): one
    behind the robot is not what it goes round."""
    near = min(ring_layout(sonar).span, key=lambda i: ranges[i])
    if ranges[near] >= sonar.max_range:
        return None
    x, y = echo_points(pose, ranges, sonar)[near]
    delta = wrap_angle(object_angle(pose, aim)
                       - math.atan2(y - pose[1], x - pose[0]))
    dead = math.radians(deadband_deg)
    if abs(delta) < dead or abs(delta) > math.pi - dead:
        return None
    return LEFT_TURN if delta > 0.0 else RIGHT_TURN


PATH_SLACK = 0.01
"""How much (m) of the map path's room beyond the body
:func:`path_margin` leaves out: the robot runs beside the path's cell
centres, not on them."""


def path_margin(plan, pose, *, body: float, path_error: float,
                reach: float) -> float:
    """How much wider than the body (m) the stopping rule sweeps for a
    robot whose position may run ``path_error`` from where its commands
    take it (``robot.path_error``; 0 for the kinematic plant).

    **The rule.** A physical robot's tyres slip (the shipped multibody
    robot ran up to 39 mm from its commanded motion within 0.5 s,
    ``MULTIBODY_PATH_ERROR``), so the body may be that much wider than the
    disc the stopping rule sweeps; the rule sweeps the wider disc. But a
    gap the map's path goes through may leave less: there the margin is
    the room the path's tightest cell within ``reach`` (m of path ahead of
    the point nearest the robot) leaves beyond the body, less
    ``PATH_SLACK``. So the robot still enters the narrow gaps its path
    goes through (BARN's), and elsewhere passes with the error to spare:
    the multibody robot's least clearance on the paper runs rose from
    0.071 m to 0.104 m (docs/multibody.md, where a wider sweep for every
    robot and everywhere is measured too). Without a plan (nothing seen
    yet), 0."""
    if path_error <= 0.0 or plan is None:
        return 0.0
    path = plan.path
    nearest = int(np.argmin(np.hypot(path[:, 0] - pose[0],
                                     path[:, 1] - pose[1])))
    ahead = path[nearest:]
    along = np.concatenate(([0.0], np.cumsum(np.hypot(
        *np.diff(ahead, axis=0).T))))
    stretch = ahead[along <= reach]
    nx, ny = plan.clearance.shape
    i = np.clip(np.floor((stretch[:, 0] - plan.origin[0]) / CELL).astype(
        int), 0, nx - 1)
    j = np.clip(np.floor((stretch[:, 1] - plan.origin[1]) / CELL).astype(
        int), 0, ny - 1)
    room = float(plan.clearance[i, j].min()) - body - PATH_SLACK
    return min(path_error, max(0.0, room))


def stopping_speed(room: float, brake: float, latency: float) -> float:
    """The largest speed (m/s) from which the robot stops within ``room``
    (m): it drives on at that speed for ``latency`` (s) before the brake
    (m/s²) acts, so v·latency + v²/(2·brake) = room."""
    if room <= 0.0:
        return 0.0
    return brake * (math.sqrt(latency * latency + 2.0 * room / brake)
                    - latency)


def rotation_speed(*, robot: RobotParams, sonar: SonarParams, dt: float,
                   brake: float) -> float:
    """The wheel speed v_c (m/s) of extended's turns on the spot
    (eqs. 11-12 at this v_c in place of the paper's 0.04 m/s).

    **The turning rule.** A turn on the spot ends on a reading: the paper's
    when the followed side's cone holds an echo again (section III-C),
    the look's when a cone holds the object or the carrot. That reading
    is a period old when the planner ends the turn, and the wheels then
    brake at ``brake``, so the heading runs on by (v_c·dt + v_c²/(2a))/b
    (b the half axle: each wheel's arc over b). The turn must stop with
    the thing it turned to still in the cone that saw it: within half a
    cone, b·(beam_width/2) of wheel arc, so v_c is
    :func:`stopping_speed` of that room, and at most v_max. A disc
    turning about its centre sweeps nothing, so no other room is needed.
    With the defaults (b = 0.167 m, 30° cones, dt = 0.1 s, a = 1 m/s²):
    room 0.044 m, v_c = 0.21 m/s (1.27 rad/s, 7.3° a period), against
    the paper's 0.04 m/s (0.24 rad/s). At dt = 0.05 s: 0.25 m/s."""
    room = robot.half_axle * math.radians(sonar.beam_width_deg) / 2.0
    return min(robot.v_max, stopping_speed(room, brake, dt))


def unseen_echoes(pose, points, sonar, reach: float) -> tuple:
    """The remembered echo points (world (u, v), e.g. the echo map's cell
    centres) within ``reach`` (m) of the robot that lie in no sonar's cone
    now: the blind wedges between the cones and the rear.

    **Choice (memory where the ring is blind).** Inside a cone the ring's
    present reading is the better knowledge (it reports the nearest echo
    there), so a remembered echo counts only where no cone looks. The
    wedges between the cones of s1/s2 and s7/s8 start at the rim, between
    mounts 40° apart: at the rim a wedge is about (2 sin 15° + 0.175) R =
    0.69 R wide (0.14 m at R = 0.2, 0.23 m at the Jackal's 0.335), so it
    scales with ``robot.body_radius`` and beside a large body it hides a
    whole BARN cylinder (0.15 m): on the Jackal's disc a cylinder the map
    held in such a wedge was hit while every reading was clear of it
    (docs/planners.md)."""
    return tuple(map(tuple, _blind_array(pose, points, sonar, reach,
                                         strict=False).tolist()))


def _blind_array(pose, points, sonar, reach: float, *, strict: bool):
    """:func:`unseen_echoes` as an (m, 2) array (``strict``: only the
    points nearer than ``reach``), compiled (``_room``): the step calls it
    each tick with the map's cells near the body, which in Python (then
    NumPy) was a sizeable part of a BARN run (docs/planners.md)."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    return _room.blind_points(
        points, float(pose[0]), float(pose[1]), float(pose[2]),
        body_beam_angles(sonar), math.radians(sonar.beam_width_deg) / 2.0,
        float(sonar.mount_radius), float(sonar.max_range), float(reach),
        strict)


def free_distance(pose, ranges, direction: float, sonar, body: float,
                  remembered=(), spread: float = 0.0) -> float:
    """How far (m) a disc of radius ``body`` at ``pose`` can move along the
    world direction ``direction`` before it touches an echo, and no farther
    than the ring has seen that way: d_e when no echo is in its path, 0
    when no cone holds that direction (nothing there was seen).

    An echo may lie anywhere on its cone's arc: the arc's edges, centre
    and its point nearest ``direction`` (the worst for a body moving that
    way) stand for it.

    ``remembered``: echo points (world) that count as well
    (:func:`unseen_echoes`), each taken as a disc of radius ``spread``
    (where in its map cell the echo was is not known). Compiled
    (``_room.free_along``): the speed rule asks it for several directions
    a step."""
    return _room.free_along(
        float(pose[0]), float(pose[1]), float(pose[2]), float(direction),
        *_ring_args(ranges, sonar), float(body),
        np.asarray(remembered, dtype=float).reshape(-1, 2), float(spread))


def _ring_args(ranges, sonar) -> tuple:
    """(ranges, body angles, half, cover half, d_e, mount radius): the
    ring's part of the arguments of ``_room``'s kernels; ``cover half`` is
    :func:`beam_covering`'s, which decides that no cone holds a
    direction."""
    ranges, angles = np.asarray(ranges, dtype=float), body_beam_angles(sonar)
    if ranges.shape != angles.shape:
        raise ValueError(f"{len(ranges)} ranges for a ring of "
                         f"{len(angles)} sonars")
    return (ranges, angles,
            math.radians(sonar.beam_width_deg) / 2.0,
            math.radians(max(sonar.beam_width_deg, 1e-9)) / 2.0,
            float(sonar.max_range), float(sonar.mount_radius))


CELL_SPREAD = CELL / math.sqrt(2.0)
"""Half a map cell's diagonal (m): how far from its cell's centre a
remembered echo may have been.

**Choice.** The stopping rule takes a remembered echo as its point
(``spread`` 0; the echo point the map keeps for its cell),
the same point the map's search measures the blocked radius R from: a
path the search allows is one the rule lets the robot drive (where the
search lets a path within R of the point, less the echo's spread, that
cell costs more than the soft band, ``_echo_map``). With the echo as a
disc of this radius the two disagreed wherever the path ran between R and
R + 3.5 cm of a cell, and the robot stood beside it until forgetting
freed it (docs/planners.md, "Measured choices of the code")."""
TURN_SAMPLE_DEG = 15.0
"""Spacing (°) of the directions between the heading and the reference's
that :func:`paced_step` checks (half a cone)."""
SHARP_TURN_DEG = 30.0
"""A reference this far (°) off the heading is a sharp turn."""
TURN_SPEED = 0.15
"""Speed (m/s) below which a sharp turn may start."""
SPIN_BEARING_DEG = 45.0
"""The largest bearing (°) of a reference: a turn beyond it is made with
the reference at this bearing (cos 45° still moves the robot at 0.7 of
the asked speed, which is 0 for a turn past 90°)."""
MIN_STEP = 1e-6
"""The shortest reference step (m): a robot paced to a stop still turns
towards the reference (the controller steers by its bearing, which a
reference at the robot itself has not), and creeps at the controller's
distance gain times this (10 µm/s at Δt = 0.1 s). At 1 mm it crept
1 cm/s into the wall it had stopped for while it turned."""


ROLL_SLACK = 1e-3
"""A robot that rolls less than this (m) a period is standing (braked
straight, it creeps at most MIN_STEP a period): the straight brake of
:func:`paced_step` is for one still rolling."""


def paced_step(pose, ranges, goal, mode, reference, *, last_speed: float,
               moving: float, turning: float = 0.0,
               v_max: float, brake: float, dt: float, margin: float,
               body: float, sonar, remembered=(), spread: float = 0.0):
    """(speed, reference): the step the rules chose, resized to the speed
    the robot may drive at (``speed_rule``).

    **The stopping rule.** The robot must always be able to stop, short of
    ``margin`` from the nearest echo in its way, within what its sonars
    have seen. A reading is one period old when it acts (the sonar samples
    at t, the planner's reference drives the plant from t + dt), so the
    robot covers v·dt before it brakes, then v²/(2a):

        v·dt + v²/(2a) ≤ (free − margin)/2 − v_last·dt

    where ``free`` is :func:`free_distance` along the heading and every
    direction up to the reference's (a turning robot sweeps them) and up
    to where the present turn rate ``turning`` (rad/s, as driven over the
    last period) carries the heading while the robot stops,
    ω·(dt + v_now/a) (at 0.4 m/s and 1 rad/s, 29° past the heading), a
    the ``brake``. The half: the echo may be another robot coming as fast
    and braking by the same rule, so the gap closes from both ends. v_last·dt:
    what lies just beyond d_e now may be seen that much inside it next
    period. With the defaults (sonar period dt = 0.1 s, d_e = 0.65 m,
    a = 1 m/s², margin d_s_min = 0.05 m) an open way allows 0.6 m/s: the
    paper robot's v_max = 0.4 m/s needs 0.37 m of the 0.65 m seen free
    (0.04 m of latency, 0.08 m of braking, 0.04 m of reserve, doubled, and
    the margin); a robot with v_max = 1 m/s cruises at 0.6 m/s. A
    direction no cone holds was not seen: the robot turns on the spot
    (``MIN_STEP``) until a cone holds it. Near the object the rule brakes
    for it too (room d_ro), so a fast robot does not pass through the goal
    tolerance. The speed is cos(turn) of that (0 past 90°); a sharp turn
    (``SHARP_TURN_DEG``) starts only below ``TURN_SPEED``, and the
    reference's bearing is bounded to ``SPIN_BEARING_DEG``.

    The speed rises by at most ``brake``·dt a period (the robot never asks
    its wheels for more than they give) and never exceeds ``v_max``.
    Outside tracking and avoidance the robot turns on the spot or stands:
    speed 0, the reference as the rules gave it.

    ``remembered``, ``spread``: echo points no cone sees now that count
    in ``free`` too (:func:`unseen_echoes`, :func:`free_distance`)."""
    if mode not in (Mode.MOTION_TRACKING, Mode.OBSTACLE_AVOIDANCE):
        return 0.0, reference
    du, dv = reference[0] - pose[0], reference[1] - pose[1]
    if math.hypot(du, dv) < 1e-12:
        return 0.0, reference
    direction = math.atan2(dv, du)
    turn = wrap_angle(direction - pose[2])
    # A turning robot sweeps every direction between its heading and the
    # reference's, and, turning now, those its turn rate carries it
    # through before it stands (the heading lags the reference: on a
    # curve it runs past the reference's bearing of the moment); the
    # least free distance of them, each TURN_SAMPLE. Without the second,
    # a 1 m/s robot curving right round a cylinder at 15° a period, the
    # carrot 15-20° right, touched the cylinder beside it
    # (docs/planners.md, "Measured choices of the code").
    sweep = turning * (dt + moving / brake)
    low, high = min(0.0, turn, sweep), max(0.0, turn, sweep)
    count = 1 + int((high - low) / math.radians(TURN_SAMPLE_DEG))
    free = _room.least_free(
        float(pose[0]), float(pose[1]), float(pose[2]), low, high, count,
        *_ring_args(ranges, sonar), float(body),
        np.asarray(remembered, dtype=float).reshape(-1, 2), float(spread))
    d_ro = distance_to_object(pose, goal)
    # What lies just beyond d_e now may be seen a period's travel inside
    # it next: the room keeps that travel too.
    reserve = max(last_speed, moving) * dt
    # An echo may be another robot coming as fast, braking by this same
    # rule: the gap closes from both ends, so each stops within half of
    # it (without the half, 4 of the 15 crossings ended in a contact
    # between two robots meeting at the centre).
    room = 0.5 * (free - margin) - reserve
    speed = min(v_max, last_speed + brake * dt,
                stopping_speed(room, brake, dt),
                stopping_speed(d_ro, brake, dt))
    # Slow with turning: the speed asked is cos(turn) of the rule's, 0
    # past 90° (the step below is lengthened so that the controller's
    # along-track error does not take cos again): without this factor a
    # fast robot collides where it turns (docs/planners.md, "Measured choices of the code").
    speed *= max(0.0, math.cos(turn))
    if stopping_speed(room, brake, dt) <= 0.0 and moving * dt > ROLL_SLACK:
        # No room left and still rolling: brake straight. The plant
        # ramps both wheels by one factor, so a turn asked while braking
        # slows the braking (the wheel that changes most sets the pace):
        # at 0.09 m/s, turning at 45° of bearing, P slowed by 0.02 m/s a
        # period instead of a·dt = 0.1 (docs/planners.md, "Measured
        # choices of the code").
        return 0.0, step_towards(pose, pose[2], MIN_STEP)
    if abs(turn) > math.radians(SHARP_TURN_DEG) and moving > TURN_SPEED:
        # A sharp turn at speed is made after braking straight: a robot
        # that turns while it brakes sweeps what the rule above did not
        # check (at 1 m/s, a 90° turn in 0.6 s into a wall); braking
        # straight stays within it.
        return 0.0, step_towards(pose, pose[2], MIN_STEP)
    if abs(turn) > math.radians(SPIN_BEARING_DEG):
        # The controller turns at a rate of the reference's bearing: a
        # bounded bearing keeps a turn on the spot to a few degrees a
        # period, so that the sonars see where the body turns to before
        # it gets there (unbounded, a 1 m/s robot spun 24° a period).
        direction = pose[2] + math.copysign(
            math.radians(SPIN_BEARING_DEG), turn)
    # The controller drives at kp·e_x, the along-heading part of the
    # step (cos of its bearing): the step is lengthened by 1/cos, so that
    # the robot drives at the speed asked (cos(turn) of the rule's once,
    # not twice; docs/planners.md, "Measured choices of the code").
    along = math.cos(wrap_angle(direction - pose[2]))
    return speed, step_towards(pose, direction, max(MIN_STEP, min(
        speed * dt / along, d_ro)))


def tangent_view(pose, ranges, goal, params, sonar):
    """(seen, d_reach) of the TangentBug leave test on the ring's cones.

    ``seen`` is None when no cone holds the object's direction (the rear,
    or the 20° gaps beside s1/s8); else whether the way there is free: that
    cone without an echo nearer than the object, and its neighbours
    (:data:`NEIGHBOUR_DEG`) without one nearer than d_s (room for the body
    beside the free line).
    ``d_reach`` is the distance to the object of the farthest point seen
    free on that line."""
    bearing = wrap_angle(object_angle(pose, goal) - pose[2])
    i = beam_covering(bearing, sonar)
    if i is None:
        return None, math.inf
    free, d_reach = free_way(pose, ranges, goal, sonar)
    if free and any(ranges[j] < params.d_s
                    for j in _neighbours(angles_key(sonar), i)):
        free = False
    return free, d_reach


NEIGHBOUR_DEG = 20.0
"""The beams within this (°) of a beam's centre are its neighbours as
well as the two beside it in the ring's order (:func:`tangent_view`).

**Choice (another ring).** The paper's ring has no two beams nearer than
20° (the front pair), so for it the neighbours are the two beside it, as
before; on a dense ring (a laser's 0.375° beams) the two beside it would
check a sliver, and this keeps the room checked beside the free line at
least the paper ring's."""


@functools.lru_cache(maxsize=4096)
def _neighbours(angles_deg: tuple, i: int) -> tuple:
    return tuple(j for j in range(len(angles_deg)) if j != i and (
        abs(j - i) == 1
        or abs((angles_deg[j] - angles_deg[i] + 180.0) % 360.0 - 180.0)
        <= NEIGHBOUR_DEG))


class ExtendedPlanner(SonarPlanner):
    """The paper's planner with hit-point memory, a TangentBug leave rule
    and a safety distance that adapts to the gap.

    .. pydrake_system::

        name: ExtendedPlanner
        input_ports:
        - pose
        - ranges
        - goal
        output_ports:
        - reference
        - mode

    Ports and update as ``AdaptivePathPlanner``; with every switch off
    (``speed_rule`` too) it computes exactly what the paper's planner does
    (tested). Like every planner of the base class it starts its memory
    afresh (the echo map included) when the ``goal`` input moves farther
    than ``goal_change_tolerance`` (``SonarPlanner``'s moving goal).

    - ``adaptive_d_s``: each step runs the paper's rules with d_s from
      :func:`gap_safety_distance`. The paper's fixed d_s makes every gap
      narrower than body + 2·d_s a wall.
    - ``tangent_leave``: while following, leave for motion tracking when
      the cone holding the object's direction is free, the way is clear
      (:func:`in_the_way`), and d_reach < d_followed - the leave margin
      (``tangent_leave_margin`` R)
      (Kamon, Rivlin & Rimon 1998). The paper's situation 1 asks for d_ro
      below its running minimum over the whole run, which a robot that had
      to back away round an obstacle never meets again.
    - ``tangent_leave`` also looks: when the object's direction lies in no
      sonar cone (the ring sees ±105° only) and a free way there could beat
      d_followed, the robot turns in place towards the object until a cone
      holds it, at most once every ``look_spacing`` R of following, and then
      makes the leave test.
    - ``reverse_after``: once per avoidance, when d_ro has grown
      ``reverse_after`` above its value at the hit, t_r flips and the robot
      follows the obstacle back the other way: a bounded search, so that a
      cluster that joins the outer wall is not followed round the world
      (BARN world 0: the paper's planner follows the right wall down and
      round; with this it turns back and reaches the object).
    - ``hit_memory``: a hit point is remembered once the robot has followed
      the obstacle ``hit_departed`` R from it; arriving within ``hit_radius`` R
      of a remembered hit point (following again, or meeting the obstacle
      there again from tracking) flips t_r (Bug-family): the way round
      that side was tried.
    - ``goal_side`` (off by default, measured, see ``goal_side_tie_deg``):
      at a hit, t_r from :func:`goal_side_turn` instead of eq. (7) when the
      free gaps of the two sides are clearly unequal.
    - ``squeeze_guard`` (off by default, measured, see
      :func:`gap_safety_distance`): with ``adaptive_d_s``, the paper's d_s
      comes back where an echo beside the robot is nearer than d_s_min.
    - ``echo_map``: the echo points seen so far, kept as grid cells in the
      memory, a path to the object on them (unknown is free), and a carrot
      on that path that the rules steer by in place of the object (see
      :meth:`_guided_step`). The reactive rules cannot see that the
      boundary they follow leads away: the eight cones see ±105° and
      nothing of where the robot has been.
    - ``speed_rule``: the rules above choose where to go; how far each
      step goes is :func:`paced_step` (the robot's ``v_max`` where the way
      is clear, slower where it could not stop within what the sonars
      have seen).

    **Any body.** Every length this planner derives from the body is a
    multiple of ``robot.body_radius`` R: the map's blocked radius
    (1 + ``map_margin``) R and its soft band (``_echo_map``; its escape
    zone is a length, ``ESCAPE``, on purpose), the corridor of
    :func:`way_is_clear` (half-width R), the hit radii (``hit_radius``, ``hit_departed``), the leave margin
    (``tangent_leave_margin``), the look spacing and the body the stopping
    rule sweeps. The multiples reproduce the lengths tuned at R = 0.2 m.
    The ring's blind wedges beside the rim grow with R too (about 0.69 R
    wide at the rim between s1/s2 and s7/s8, wide enough to hide a BARN
    cylinder beside the Jackal's 0.335 m): there the echo map stands in
    for the ring in the stopping rule (:func:`unseen_echoes`).
    The safety distances d_s and d_s_min are not: they are clearances
    from the body edge, which sensing and control errors set, not the
    body's size.

    ``robot`` (keyword-only, default ``RobotParams()``) gives v_max, the
    body radius and a_max (the deceleration of the stopping rule;
    ``EXTENDED_A_MAX`` where it is 0).
    """

    def __init__(self, *, params: PlannerParams = None,
                 sonar: SonarParams = None, robot: RobotParams = None):
        super().__init__(params=params, sonar=sonar, robot=(
            robot if robot is not None else RobotParams()))
        robot = self._robot
        raise_problems(robot.problems(), type(self).__name__)
        p = self._params
        body = self._body = float(robot.body_radius)
        self._hit_radius = p.hit_radius * body
        self._hit_departed = p.hit_departed * body
        self._leave_margin = p.tangent_leave_margin * body
        self._look_spacing = p.look_spacing * body
        self._map_margin = p.map_margin * body
        self._replan_steps = max(1, round(p.replan_period / p.dt))
        self._min_follow_steps = round(p.min_follow / p.dt)
        self._brake = float(robot.a_max) or EXTENDED_A_MAX
        # The blind echoes that count lie within this reach; one box of
        # map blocks round the robot holds them and serves the map's
        # update too (_blind_echoes, with_echoes' near).
        self._blind_reach = body + CELL_SPREAD + self._sonar.max_range
        self._box_reach = box_reach(self._sonar, self._blind_reach)
        self._path_error = float(robot.path_error)
        # The rules below place each reference d_n ahead; with the speed
        # rule that is the longest step (v_max · dt), and paced_step
        # shortens it.
        self._rules = dataclasses.replace(
            p, d_n=robot.v_max * p.dt) if p.speed_rule else p
        # With a path on the map the reactive step runs without the rules
        # that guess at what the map knows (_guided_step): made once, not
        # each step (a replace of PlannerParams checks every field).
        self._mapped_rules = dataclasses.replace(
            self._rules, tangent_leave=False, reverse_after=0.0,
            hit_memory=False, goal_side=False)

    robot = copied_property(
        "_robot",
        "A copy of the robot parameters the planner paces itself by "
        "(RobotParams).")

    def initial_memory(self):
        return ExtendedMemory()

    def step(self, memory, pose, ranges, goal):
        p = self._rules
        # Cleaned once here: the steps below take them cleaned (each
        # cleaned them again, four times a tick in all).
        ranges = clean_ranges(ranges, self._sonar.max_range)
        if not p.echo_map:
            memory, mode, reference = self._reactive_step(
                memory, pose, ranges, goal, p)
        else:
            memory, mode, reference = self._guided_step(
                memory, pose, ranges, goal)
        if not p.speed_rule:
            return memory, mode, reference
        last = memory.last_pose
        moving = 0.0 if last is None else math.hypot(
            pose[0] - last[0], pose[1] - last[1]) / p.dt
        turning = 0.0 if last is None else wrap_angle(
            pose[2] - last[2]) / p.dt
        speed, reference = paced_step(
            pose, ranges, goal, mode,
            reference, last_speed=memory.speed, moving=moving,
            turning=turning,
            v_max=self._robot.v_max,
            brake=self._brake, dt=p.dt, margin=p.d_s_min,
            body=self._body + path_margin(
                memory.plan, pose, body=self._body,
                path_error=self._path_error, reach=self._sonar.max_range),
            sonar=self._sonar, remembered=self._blind_echoes(memory, pose),
            # 0, not CELL_SPREAD: a remembered echo is taken at its
            # cell's centre, as the map's search takes it (the choice is
            # CELL_SPREAD's docstring).
            spread=0.0)
        return memory.but(speed=speed, last_pose=(
            float(pose[0]), float(pose[1]), float(pose[2]))), mode, reference

    def _blind_echoes(self, memory, pose):
        """The echo map's echo points near the body that no cone sees
        now (:func:`unseen_echoes`): the stopping rule brakes for them as
        for a reading. Near: within R + ``CELL_SPREAD`` + d_e, the
        farthest a cell can touch a step the rule allows."""
        if memory.echoes is None or not len(memory.echoes):
            return ()
        cells = memory.echoes.points_near(pose, self._box_reach)
        return _blind_array(pose, cells, self._sonar, self._blind_reach,
                            strict=True)

    def _step_d_s(self, ranges, p) -> float:
        """This step's d_s (``adaptive_d_s``), else ``p``'s. The rules and
        the mapped rules differ in no field it reads, so a step works it
        out once for both."""
        if p.adaptive_d_s:
            return gap_safety_distance(ranges, p, self._sonar)
        return p.d_s

    @staticmethod
    def _step_params(p, d_s: float):
        """``p`` with this step's d_s: a copy with one field changed,
        built without ``dataclasses.replace``, whose field walk cost
        8.5 us, twice a tick (``d_s`` lies in [d_s_min, d_s] by
        :func:`gap_safety_distance`, so there is nothing to check)."""
        if d_s == p.d_s:
            return p
        new = object.__new__(type(p))
        new.__dict__.update(p.__dict__)
        new.__dict__["d_s"] = d_s
        return new

    def _guided_step(self, memory, pose, ranges, goal):
        """``echo_map``: the reactive rules, steered by a path on the map.

        The map takes every echo (also those beyond the object: the map is
        of obstacles, not of this object's way). A path is searched again
        every ``replan_period`` and at once when a new echo cell lies on the
        present one. With no path, the reactive step as the switches say.
        With one, its carrot replaces the object where the reactive rules
        choose a direction, and the TangentBug leave, the turn back and the
        hit memory (which guess at what the map knows) are off:

        - tracking heads for the carrot while the way there is clear
          (:func:`way_is_clear`, the body's corridor) and no echo is
          nearer than d_s_min; else eq. (9) follows the obstacle. Robot
          state selection (r_s) is not used: it compares the obstacle's
          side with the object's direction, which the carrot replaces;
        - at a hit, t_r goes round by the side the path goes
          (:func:`path_side`), and again at every new plan while following;
        - following ends (for tracking the carrot) as soon as that way is
          clear; with the carrot outside every cone the robot first turns
          in place to look (as ``tangent_leave`` does for the object).

        Eq. (8)-(9) with the safety distance (adaptive or not) stay the
        reactive layer that keeps the body clear."""
        p, s = self._rules, self._sonar
        step = memory.step + 1
        echoes, new = (memory.echoes or EchoMap()).with_echoes(
            pose, ranges, s, step, near=self._box_reach)
        plan = memory.plan
        replan = self._replan_steps
        age = replan if memory.plan_age is None else (memory.plan_age + 1)
        if age >= replan and p.forget_after > 0.0:
            # Tried and not kept: forgetting spares a blind cell within
            # the body's reach before it stops. On the crossings a robot
            # then stood beside another's trail for good
            # (docs/planners.md, "Measured choices of the code").
            echoes = echoes.forgetting(
                step - round(p.forget_after / p.dt))
        if age >= replan or (plan is not None and plan.blocked_by(new)):
            plan, age = plan_path(echoes, pose, goal,
                                  body_radius=self._body,
                                  margin=self._map_margin,
                                  keep_right=p.keep_right), 0
        memory = memory.but(echoes=echoes, plan=plan, plan_age=age,
                            step=step)
        d_s = self._step_d_s(ranges, p)
        if plan is None:
            return self._reactive_step(memory, pose, ranges, goal, p, d_s)
        # Nothing seen yet: the object itself, as the paper tracks it (a
        # carrot on the grid would be off the line by up to half a cell).
        aim = carrot(plan, pose) if len(echoes) else (
            float(goal[0]), float(goal[1]))
        before = memory.paper.mode
        memory, mode, reference = self._reactive_step(
            memory, pose, ranges, goal, self._mapped_rules, d_s)
        if mode == Mode.GOAL_REACHED:
            return memory, mode, reference
        params = self._step_params(p, d_s)
        dropped = beyond_object_dropped(
            ranges, distance_to_object(pose, goal), s.max_range)
        # Tracking the carrot has no eq. (8): it may start only with nothing
        # in the way and no echo nearer than d_s_min beside the robot
        # either. Without the second part the robot, turning towards a
        # carrot, grazed a cylinder at its side (s8 read 0.01 m;
        # docs/planners.md, "Measured choices of the code").
        clear = way_is_clear(pose, dropped, aim, s, self._body) and (
            min(dropped) >= p.d_s_min)
        paper = memory.paper

        def track():
            return (memory.but(
                paper=dataclasses.replace(paper, mode=Mode.MOTION_TRACKING),
                hit=None, departed=False, followed=0, d_followed=math.inf,
                looking=False, looked_at=None, d_hit=math.inf,
                reversed=False), Mode.MOTION_TRACKING,
                step_towards(pose, object_angle(pose, aim), params.d_n))

        entering = before == Mode.MOTION_TRACKING
        if clear and (entering or memory.followed >= self._min_follow_steps):
            return track()
        if mode == Mode.MOTION_TRACKING:
            # The paper tracks past an echo beside it (r_s = 1), or leaves
            # by its own rule; the carrot may lie on that side, or the
            # avoidance is too young to end: follow by eq. (9) instead.
            mode = Mode.OBSTACLE_AVOIDANCE
            paper = dataclasses.replace(paper, mode=mode)
            if entering:
                paper = dataclasses.replace(
                    paper, d_hit=distance_to_object(pose, goal))
            reference = step_towards(pose, avoidance_heading(
                pose[2], dropped, paper.t_r, params=params, sonar=s),
                params.d_n)
        memory = memory.but(followed=0 if entering else memory.followed + 1)
        looking, looked_at = memory.looking, memory.looked_at
        if not entering:
            # The carrot outside every cone (behind, as often when the
            # path turns back): turn in place until a cone holds it, then
            # the leave test above; at most once per look_spacing of
            # following. A disc turning in place sweeps nothing.
            bearing = wrap_angle(object_angle(pose, aim) - pose[2])
            here = (float(pose[0]), float(pose[1]))
            if beam_covering(bearing, s) is None:
                if looking or looked_at is None or math.hypot(
                        here[0] - looked_at[0],
                        here[1] - looked_at[1]) > self._look_spacing:
                    return (memory.but(paper=paper, looking=True,
                                       looked_at=here),
                            Mode.SELF_ROTATION_CCW if bearing > 0.0
                            else Mode.SELF_ROTATION_CW, here)
            elif looking:
                looking, looked_at = False, here
        memory = memory.but(looking=looking, looked_at=looked_at)
        if mode == Mode.OBSTACLE_AVOIDANCE and (entering or age == 0):
            side = path_side(pose, dropped, aim, s,
                             deadband_deg=p.side_deadband_deg)
            if side is not None and side != paper.t_r:
                paper = dataclasses.replace(paper, t_r=side)
                reference = step_towards(pose, avoidance_heading(
                    pose[2], dropped, side, params=params, sonar=s),
                    params.d_n)
        return memory.but(paper=paper), mode, reference

    def _reactive_step(self, memory, pose, ranges, goal, p, d_s=None):
        """The paper's step with the reactive additions that ``p`` turns
        on (``ranges`` cleaned; ``d_s``: this step's, worked out here
        when not given)."""
        s = self._sonar
        params = self._step_params(
            p, self._step_d_s(ranges, p) if d_s is None else d_s)
        prev = memory.paper
        paper, reference = plan_step(prev, pose, ranges, goal,
                                     params=params, sonar=s)
        mode = paper.mode
        here = (float(pose[0]), float(pose[1]))
        if p.goal_side and prev.mode == Mode.MOTION_TRACKING and (
                mode == Mode.OBSTACLE_AVOIDANCE):
            dropped = beyond_object_dropped(
                ranges, distance_to_object(pose, goal), s.max_range)
            t_r = goal_side_turn(pose, dropped, goal, s,
                                 tie_deg=p.goal_side_tie_deg)
            if t_r is not None and t_r != paper.t_r and area_has_echo(
                    dropped, t_r, s.max_range, ring_layout(s)):
                paper = dataclasses.replace(paper, t_r=t_r)
                reference = step_towards(pose, avoidance_heading(
                    pose[2], dropped, t_r, params=params, sonar=s),
                    params.d_n)
        if mode in (Mode.MOTION_TRACKING, Mode.GOAL_REACHED):
            return (memory.but(
                paper=paper, hit=None, departed=False, d_followed=math.inf,
                looking=False, looked_at=None, d_hit=math.inf,
                reversed=False), mode, reference)
        d_ro = distance_to_object(pose, goal)
        dropped = beyond_object_dropped(ranges, d_ro, s.max_range)
        hits, hit, departed = memory.hits, memory.hit, memory.departed
        if p.hit_memory:
            entering = prev.mode == Mode.MOTION_TRACKING
            if entering:
                hit, departed = here, False
            flip = None
            for k, (u, v, t_r) in enumerate(hits):
                if math.hypot(here[0] - u, here[1] - v) < self._hit_radius and (
                        entering or departed):
                    flip = k
                    break
            if flip is not None:
                u, v, t_r = hits[flip]
                paper = dataclasses.replace(paper, t_r=1 - t_r)
                hits = hits[:flip] + ((u, v, paper.t_r),) + hits[flip + 1:]
                hit, departed = here, False
                if mode == Mode.OBSTACLE_AVOIDANCE:
                    reference = step_towards(pose, avoidance_heading(
                        pose[2], dropped, paper.t_r, params=params, sonar=s),
                        params.d_n)
            elif hit is not None and not departed and math.hypot(
                    here[0] - hit[0], here[1] - hit[1]) > self._hit_departed:
                departed = True
                hits = hits + ((hit[0], hit[1], paper.t_r),)
        d_hit, turned_back = memory.d_hit, memory.reversed
        if prev.mode == Mode.MOTION_TRACKING:
            d_hit, turned_back = d_ro, False
        if p.reverse_after > 0.0 and not turned_back and (
                d_ro > d_hit + p.reverse_after):
            # Bounded search along the boundary: the way round this side
            # leads away from the object; try the other side, once.
            turned_back = True
            paper = dataclasses.replace(paper, t_r=1 - paper.t_r)
            hit, departed = None, False
            if mode == Mode.OBSTACLE_AVOIDANCE:
                reference = step_towards(pose, avoidance_heading(
                    pose[2], dropped, paper.t_r, params=params, sonar=s),
                    params.d_n)
        memory = memory.but(d_hit=d_hit, reversed=turned_back)
        d_followed = memory.d_followed
        looking, looked_at = memory.looking, memory.looked_at
        if p.tangent_leave:
            for (x, y), r in zip(echo_points(pose, dropped, s), dropped):
                if r < s.max_range:
                    d_followed = min(d_followed,
                                     math.hypot(x - goal[0], y - goal[1]))
            seen, d_reach = tangent_view(pose, dropped, goal, params, s)
            if seen is None:
                # The object's direction is outside every cone. Worth a
                # look only if a free way there could beat d_followed.
                promising = (d_ro - s.mount_radius - s.max_range
                             < d_followed - self._leave_margin)
                if looking or (promising and (looked_at is None or math.hypot(
                        here[0] - looked_at[0], here[1] - looked_at[1])
                        > self._look_spacing)):
                    bearing = wrap_angle(object_angle(pose, goal) - pose[2])
                    turn = (Mode.SELF_ROTATION_CCW if bearing > 0.0
                            else Mode.SELF_ROTATION_CW)
                    return (memory.but(
                        hits=hits, hit=hit, departed=departed,
                        d_followed=d_followed, looking=True,
                        looked_at=here), turn, here)
            else:
                if looking:
                    looking, looked_at = False, here
                # The way must also be clear as the paper's own leave asks
                # (no echo of s3..s6): without it a run may end in a
                # collision just after a leave (docs/planners.md, "Measured choices of the code").
                if seen and d_reach < d_followed - self._leave_margin and not (
                        in_the_way(dropped, params=params, sonar=s)):
                    return (memory.but(
                        paper=dataclasses.replace(
                            paper, mode=Mode.MOTION_TRACKING), hits=hits,
                        hit=None, departed=False, d_followed=math.inf,
                        looking=False, looked_at=None, d_hit=math.inf,
                        reversed=False),
                        Mode.MOTION_TRACKING,
                        step_towards(pose, object_angle(pose, goal),
                                     params.d_n))
        return (memory.but(
            paper=paper, hits=hits, hit=hit, departed=departed,
            d_followed=d_followed, looking=looking, looked_at=looked_at),
            mode, reference)
