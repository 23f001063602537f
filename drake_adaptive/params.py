"""Typed parameter sets, with the paper's values (eqs. 13-14) as defaults.

Values the paper leaves open carry defaults chosen here; each says why.
All lengths are metres, speeds m/s, angles as noted, times seconds.
"""

import dataclasses
import math


def _paper_sonar_angles() -> list[float]:
    return [-90.0, -50.0, -30.0, -10.0, 10.0, 30.0, 50.0, 90.0]


@dataclasses.dataclass
class RobotParams:
    """The differential-drive robot of eq. (2) and eq. (13)."""

    wheel_radius: float = 0.0925
    """r of eq. (13). The kinematics of eq. (2) work in wheel *linear*
    speeds, so r only matters to a caller converting to wheel rad/s."""

    half_axle: float = 0.167
    """b of eq. (13): half the distance between the two driving wheels."""

    v_max: float = 0.4
    """Bound on each wheel's linear speed, eq. (13)."""

    body_radius: float = 0.2
    """Radius of the disk that stands for the robot body in collision checks
    and on which the sonars sit. Not in the paper: eq. (13)'s b = 0.167 m and
    the eight-sonar front ring match a Pioneer-class robot (about 0.4 m
    across), and the disk must contain both wheels (> b)."""


@dataclasses.dataclass
class SonarParams:
    """The eight-sonar ring of eq. (13)."""

    angles_deg: list[float] = dataclasses.field(
        default_factory=_paper_sonar_angles)
    """θ_s1..θ_s8 of eq. (13), in the paper's order and sign: positive
    *clockwise* from the heading, so s1..s4 look left. In the CCW-positive
    world frame the beam of sensor i points at θ - θ_si."""

    max_range: float = 0.65
    """d_e, the largest distance a sonar reports (not in the paper). It must
    be well above d_s, or the small heading oscillations of boundary
    following lose the echo and the robot falls into self-rotation at every
    step; and short against the gaps between obstacles, or echoes from
    obstacles that are not in the way keep the robot in avoidance. 0.65 m
    (d_s + 0.4 m) does both in the paper's worlds."""

    mount_radius: float = 0.2
    """Distance from the robot's point P to each sonar; the sonars sit on the
    body edge and look radially outward, so a range is a clearance between
    the body and the obstacle along the beam."""

    beam_width_deg: float = 30.0
    """Full width (°) of each beam's cone; the sonar reports the nearest
    echo in it, cast as ``rays_per_beam`` rays spread evenly over the cone.
    A real ultrasonic sonar's beam is some 25-30° wide. The cone matters: with
    one ray per sonar the 40° gaps between s1/s2 and s7/s8 lose a convex
    corner as soon as the robot passes it, and the robot wraps every corner
    in a stutter of avoidance and self-rotation. 0 models one ray."""

    rays_per_beam: int = 3
    """Rays cast per sonar (edges and centre of the cone)."""

    period: float = 0.1
    """Sampling period of the ring (s); the paper's Δt."""


@dataclasses.dataclass
class PlannerParams:
    """The adaptive path planner of section III, eq. (14)."""

    d_n: float = 0.004
    """Motion step of eqs. (5) and (10)."""

    l: float = 0.1
    """Radius of obstacle avoidance in eq. (8)."""

    dt: float = 0.1
    """Δt, the planner's update period."""

    v_c: float = 0.04
    """Constant wheel speed of self-rotation, eqs. (11)-(12)."""

    d_s: float = 0.25
    """Safety distance of eq. (8), measured from the body edge (not in the
    paper). At d_si = d_s eq. (8) gives 90°: the robot moves along the
    obstacle. 0.25 m keeps the 0.4 m body clear of walls with room for the
    overshoot of turning at 0.4 m/s wheel speed."""

    goal_tolerance: float = 0.05
    """The object counts as reached when d_ro (eq. 3) is at most this (not in
    the paper): about a dozen motion steps d_n."""

    situation_tolerance: float = 0.001
    """Situation 1 of section III holds when d_ro is at most the running
    minimum of all past d_ro plus this (not in the paper). A quarter of d_n:
    a distance as small as the best so far, to well under one step, still
    counts as "minimal after comparing the distances in the past"."""

    leave_margin: float = 0.1
    """To leave obstacle avoidance for motion tracking, d_ro must also be at
    least this much (m) below its value where the present avoidance began
    (not in the paper; 0.1 m = l of eq. 8). Without it a robot whose way to
    the object grazes an obstacle switches between the two modes at every
    step; with it, it first follows the obstacle until it has gained l."""

    max_turn_deg: float = 170.0
    """Bound on the turn |θ_f - θ| that eq. (9) may ask for in one step. A
    request past 180° would wrap and turn the robot the other way, towards
    the obstacle; bounding it keeps the turn on the side eq. (7) chose."""

    # The switches of the ``extended`` planner (planners/extended.py); the
    # paper's planner reads none of them. Each turns one addition on or
    # off, so that its effect can be measured alone.
    hit_memory: bool = True
    """extended: remember hit points; meeting one again flips t_r."""

    tangent_leave: bool = True
    """extended: leave the boundary when the sonars show a free way to the
    object that brings d_ro below its best on this boundary (TangentBug)."""

    reverse_after: float = 1.5
    """extended: when d_ro has grown this much (m) above its value where
    the present avoidance began, the robot turns back and follows the
    obstacle the other way, once per avoidance; 0 turns it off."""

    adaptive_d_s: bool = True
    """extended: the safety distance shrinks to the gap the robot is in,
    down to ``d_s_min``."""

    d_s_min: float = 0.05
    """extended: the least safety distance (m) the adaptation may use: the
    margin by which the body stays clear of the obstacles beside it."""


@dataclasses.dataclass
class ControllerParams:
    """The PI position controller that tracks the planner's reference."""

    period: float = 0.1
    """Update period of the controller's integrator (s); the paper's Δt."""

    kp_distance: float = 10.0
    """Forward speed per metre of reference ahead of the robot (1/s). 1/Δt
    covers the planner's step d_n in one period: d_n/Δt = 0.04 m/s."""

    ki_distance: float = 0.0
    """Integral gain on the along-track error (1/s²). Zero by default: the
    planner places each reference d_n ahead of the present pose (eqs. 5 and
    10), so the along-track error is d_n by construction, not a tracking
    error, and an integral of it would only wind up."""

    kp_heading: float = 2.0
    """Turn rate per radian of heading error (1/s)."""

    ki_heading: float = 1.0
    """Integral gain on the heading error (1/s²). Along a curved boundary
    the reference direction turns steadily; the integral removes the lag a
    proportional term alone would leave. With kp = 2, ki = 1 the sampled
    heading loop has a double pole at 0.9 (critically damped). Stiffer gains
    (kp = ki = 5 was tried) made the wheel speeds chatter between ±v_max
    in obstacle avoidance, where eq. (9)'s θ_f moves with the heading
    itself: mean |Δω| per tick 0.22-0.45 rad/s on the paper runs, against
    0.05-0.12 rad/s with these."""


def wrap_angle(angle: float) -> float:
    """Wraps an angle (rad) into [-π, π)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi
