"""Boundary following with the sonar ring, shared by the Bug-family
baselines.

**Choice.** Bug2 and TangentBug assume a "boundary following" behaviour
and say nothing of how a robot with range sensors does it. The baselines
use the paper's own follower (eq. 9 over the turn area of ``t_r``, and the
self-rotation of section III-C when the obstacle is lost), so that a
comparison with the paper's planner measures the decision rules — when to
start following, in which direction, when to leave — and not two different
wall followers.
"""

import dataclasses
import math

from drake_adaptive.mode import Mode
from drake_adaptive.params import wrap_angle
from drake_adaptive.planners.paper import (
    LEFT_TURN, area_has_echo, avoidance_heading, ring_layout,
    self_rotation_mode, step_towards)
from drake_adaptive.systems.beams import body_beam_angles


@dataclasses.dataclass(frozen=True)
class Rotation:
    """Progress of a self-rotation that looks for a lost obstacle."""

    turned: float = 0.0
    last_theta: float = 0.0


def follow(pose, ranges, t_r: int, rotation, *, params, sonar):
    """One step of following the obstacle on the side ``t_r`` keeps.

    Returns (mode, reference, rotation): ``rotation`` is None while the
    obstacle is in the turn area, else the progress of the self-rotation
    looking for it (a full turn without an echo: the caller gives up)."""
    theta = pose[2]
    if area_has_echo(ranges, t_r, sonar.max_range, ring_layout(sonar)):
        theta_f = avoidance_heading(theta, ranges, t_r, params=params,
                                    sonar=sonar)
        return (Mode.OBSTACLE_AVOIDANCE,
                step_towards(pose, theta_f, params.d_n), None)
    if rotation is None:
        rotation = Rotation(0.0, theta)
    else:
        rotation = Rotation(
            rotation.turned + abs(wrap_angle(theta - rotation.last_theta)),
            theta)
    return self_rotation_mode(t_r), (pose[0], pose[1]), rotation


def turn_side(bearing: float) -> int:
    """t_r for going round an obstacle by the side of ``bearing`` (rad,
    relative to the goal direction, CCW positive): passing it with the
    obstacle on the right is a left turn."""
    return LEFT_TURN if bearing > 0.0 else 1 - LEFT_TURN


def beam_covering(bearing: float, sonar):
    """The index of the sonar whose cone holds the body-frame direction
    ``bearing`` (rad), the nearest centre line if several, or None when it
    falls between cones or behind the ring."""
    half = math.radians(max(sonar.beam_width_deg, 1e-9)) / 2.0
    best, gap = None, math.inf
    # Python floats, not NumPy scalars (the same values): every planner
    # step asks this several times.
    for i, angle in enumerate(body_beam_angles(sonar).tolist()):
        off = abs(wrap_angle(bearing - angle))
        if off <= half + 1e-9 and off < gap:
            best, gap = i, off
    return best
