"""Each rule of section III on constructed inputs (eqs. 3-12, r_s, the
situation test) and the state machine that strings them together."""

import math

import pytest

from drake_adaptive import Mode, PlannerParams, SonarParams
from drake_adaptive.planners.paper import (
    LEFT_TURN, RIGHT_TURN, PlannerMemory, avoidance_angle, avoidance_heading,
    distance_to_object, heading_error, in_the_way, intensities,
    object_angle, plan_step, robot_state, self_rotation_mode, step_towards,
    turn_command)

P = PlannerParams()
S = SonarParams()
D_E = S.max_range
NONE = [D_E] * 8


def ranges_with(**readings):
    """Ranges with s<i>=value set, e.g. ranges_with(s4=0.3)."""
    r = list(NONE)
    for name, value in readings.items():
        r[int(name[1:]) - 1] = value
    return r


def test_eq3_distance_and_eq4_object_angle_keep_the_quadrant():
    assert distance_to_object((1.0, 1.0, 0.0), (4.0, 5.0)) == 5.0
    assert object_angle((0.0, 0.0, 0.0), (-1.0, -1.0)) == pytest.approx(
        -3 * math.pi / 4)
    assert object_angle((0.0, 0.0, 0.0), (-1.0, 0.0)) == pytest.approx(
        math.pi)


def test_eq5_and_eq10_reference_is_d_n_along_the_angle():
    u_d, v_d = step_towards((1.0, 2.0, 0.3), math.pi / 3, P.d_n)
    assert (u_d, v_d) == pytest.approx(
        (1.0 + 0.004 * 0.5, 2.0 + 0.004 * math.sqrt(3) / 2))


def test_eq6_heading_error_is_wrapped():
    assert heading_error(3.0, -3.0) == pytest.approx(6.0 - 2 * math.pi)
    assert heading_error(0.2, 0.5) == pytest.approx(-0.3)


def test_intensity_is_zero_without_echo_and_clipped():
    assert intensities([D_E, 0.5, -0.1, 2.0], D_E) == pytest.approx(
        [0.0, D_E - 0.5, D_E, 0.0])


def test_eq7_turn_command():
    right_heavy = intensities(ranges_with(s6=0.3), D_E)
    left_heavy = intensities(ranges_with(s3=0.3), D_E)
    tie = intensities(ranges_with(s4=0.3, s5=0.3), D_E)
    assert turn_command(right_heavy) == LEFT_TURN   # obstacle right: turn left
    assert turn_command(left_heavy) == RIGHT_TURN
    assert turn_command(tie) == RIGHT_TURN          # Fig. 8: head-on, right


def test_eq8_avoidance_angle():
    assert avoidance_angle(P.d_s, P.d_s, P.l) == pytest.approx(math.pi / 2)
    assert avoidance_angle(P.d_s + P.l, P.d_s, P.l) == pytest.approx(
        math.pi / 4)
    assert avoidance_angle(P.d_s - P.l, P.d_s, P.l) == pytest.approx(
        3 * math.pi / 4)
    assert 0 < avoidance_angle(D_E, P.d_s, P.l) < math.pi / 2


def test_eq9_sign_follows_the_turn_direction():
    theta = 0.4
    # Left turn, s8 (right side, beam at θ - 90°) at d_s: along the wall.
    assert avoidance_heading(theta, ranges_with(s8=P.d_s), LEFT_TURN,
                             params=P, sonar=S) == pytest.approx(theta)
    # Left turn, s5 (beam θ - 10°) at d_s + l: θ_g = 45° -> θ + 35°.
    assert avoidance_heading(
        theta, ranges_with(s5=P.d_s + P.l), LEFT_TURN, params=P,
        sonar=S) == pytest.approx(theta + math.radians(35))
    # Right turn, s4 (beam θ + 10°) at d_s + l: θ - 35°.
    assert avoidance_heading(
        theta, ranges_with(s4=P.d_s + P.l), RIGHT_TURN, params=P,
        sonar=S) == pytest.approx(theta - math.radians(35))


def test_eq9_takes_the_most_constraining_echo_of_the_turn_area():
    theta = 0.0
    # s8 at d_s proposes 0°, s5 at d_s proposes -10° + 90° = 80°.
    both = ranges_with(s8=P.d_s, s5=P.d_s)
    assert avoidance_heading(theta, both, LEFT_TURN, params=P,
                             sonar=S) == pytest.approx(math.radians(80))
    # An echo only on the far side (s2), beyond d_s, is outside the
    # left-turn area and does not steer.
    far_side = ranges_with(s2=P.d_s + 0.1)
    assert avoidance_heading(theta, far_side, LEFT_TURN, params=P,
                             sonar=S) == pytest.approx(theta)
    # A far-side echo beyond d_s does not steer; one nearer than d_s and
    # nearer than the area's echoes does, with the other sign (s2's beam at
    # +50° kept on the left: 50° - θ_g).
    assert avoidance_heading(theta, ranges_with(s8=P.d_s, s2=P.d_s + 0.05),
                             LEFT_TURN, params=P, sonar=S) == pytest.approx(
                                 theta)
    squeezed = ranges_with(s8=P.d_s, s2=0.05)
    assert avoidance_heading(theta, squeezed, LEFT_TURN, params=P,
                             sonar=S) == pytest.approx(
        math.radians(50) - math.atan2(P.l, 0.05 - P.d_s))
    # ... but not when the area's own echo is nearer still.
    assert avoidance_heading(theta, ranges_with(s8=0.04, s2=0.05), LEFT_TURN,
                             params=P, sonar=S) == pytest.approx(
        -math.pi / 2 + math.atan2(P.l, 0.04 - P.d_s))
    # An echo at the body: s4's beam (+10°) turned by atan2(l, -d_s).
    close = ranges_with(s4=0.0)
    turn = avoidance_heading(theta, close, LEFT_TURN, params=P, sonar=S)
    assert turn == pytest.approx(math.radians(10) + math.atan2(P.l, -P.d_s))
    # ... and never more than max_turn_deg.
    bounded = PlannerParams(max_turn_deg=120.0)
    turn = avoidance_heading(theta, close, LEFT_TURN, params=bounded,
                             sonar=S)
    assert turn == pytest.approx(math.radians(120.0))


def test_self_rotation_direction_per_section_3c():
    assert self_rotation_mode(LEFT_TURN) == Mode.SELF_ROTATION_CW
    assert self_rotation_mode(RIGHT_TURN) == Mode.SELF_ROTATION_CCW


@pytest.mark.parametrize("t_r, theta_e, expected", [
    (LEFT_TURN, -0.5, 1),    # obstacle right, object left: different sides
    (LEFT_TURN, +0.5, 0),    # both right
    (RIGHT_TURN, +0.5, 1),   # obstacle left, object right
    (RIGHT_TURN, -0.5, 0),   # both left
    (LEFT_TURN, 0.05, 1),    # object straight ahead: on neither side
    (RIGHT_TURN, -0.05, 1),
])
def test_robot_state_r_s(t_r, theta_e, expected):
    assert robot_state(t_r, theta_e) == expected


def test_in_the_way():
    assert in_the_way(ranges_with(s3=0.6), params=P, sonar=S)
    assert not in_the_way(ranges_with(s2=0.4, s8=0.1), params=P, sonar=S)
    assert in_the_way(ranges_with(s7=P.d_s - 0.01), params=P, sonar=S)


GOAL = (3.0, 0.0)


def step(memory, pose, ranges):
    return plan_step(memory, pose, ranges, GOAL, params=P, sonar=S)


def test_tracking_without_echo_heads_for_the_object():
    memory, ref = step(PlannerMemory(), (0.0, 0.0, 1.0), NONE)
    assert memory.mode == Mode.MOTION_TRACKING
    assert ref == pytest.approx((P.d_n, 0.0))
    assert memory.d_min == pytest.approx(3.0)


def test_front_echo_starts_avoidance_and_latches_t_r():
    memory, _ = step(PlannerMemory(), (0.0, 0.0, 0.0), ranges_with(s5=0.4))
    assert memory.mode == Mode.OBSTACLE_AVOIDANCE
    assert memory.t_r == LEFT_TURN
    assert memory.d_hit == pytest.approx(3.0)
    # Now the left side sees more, but t_r is kept for this obstacle.
    memory, _ = step(memory, (0.0, 0.0, 0.0), ranges_with(s4=0.3, s5=0.5))
    assert memory.mode == Mode.OBSTACLE_AVOIDANCE
    assert memory.t_r == LEFT_TURN


def test_side_echo_while_tracking_goes_to_robot_state_selection():
    heading_at_goal = (0.0, 0.0, 0.0)
    # Object straight ahead, obstacle only at s8: r_s = 1, keep tracking.
    memory, _ = step(PlannerMemory(), heading_at_goal, ranges_with(s8=0.4))
    assert memory.mode == Mode.MOTION_TRACKING
    # Object to the right (θ_e > 0) and obstacle on the right: avoid it.
    memory, _ = step(PlannerMemory(), (0.0, 0.0, 1.0), ranges_with(s8=0.4))
    assert memory.mode == Mode.OBSTACLE_AVOIDANCE
    assert memory.t_r == LEFT_TURN


def avoiding(d_min, d_hit, t_r=LEFT_TURN):
    return PlannerMemory(mode=Mode.OBSTACLE_AVOIDANCE, t_r=t_r, d_min=d_min,
                         d_hit=d_hit)


def test_lost_obstacle_in_situation_2_starts_self_rotation():
    # d_ro = 3 > running minimum 2.5: situation 2.
    memory, ref = step(avoiding(2.5, 2.6), (0.0, 0.0, 0.0), NONE)
    assert memory.mode == Mode.SELF_ROTATION_CW
    assert ref == (0.0, 0.0)


def test_lost_obstacle_in_situation_1_with_progress_returns_to_tracking():
    memory, _ = step(avoiding(3.05, 3.5), (0.0, 0.0, 0.0), NONE)
    assert memory.mode == Mode.MOTION_TRACKING


def test_situation_1_without_progress_since_the_hit_keeps_looking():
    # A new minimum, but not l closer than where the obstacle was met.
    memory, _ = step(avoiding(3.05, 3.05), (0.0, 0.0, 0.0), NONE)
    assert memory.mode == Mode.SELF_ROTATION_CW


def test_leaving_needs_r_s_1_with_only_side_echoes():
    pose = (0.0, 0.0, 0.5)  # object 0.5 rad to the right: θ_e > 0
    # Obstacle on the left (t_r = 1), object right: r_s = 1, leave.
    left = ranges_with(s1=0.4)
    memory, _ = step(avoiding(3.05, 3.5, RIGHT_TURN), pose, left)
    assert memory.mode == Mode.MOTION_TRACKING
    # Obstacle on the right (t_r = 0), object right: r_s = 0, keep avoiding.
    right = ranges_with(s8=0.4)
    memory, _ = step(avoiding(3.05, 3.5, LEFT_TURN), pose, right)
    assert memory.mode == Mode.OBSTACLE_AVOIDANCE


def test_self_rotation_ends_on_an_echo_or_after_a_full_turn():
    rotating = PlannerMemory(mode=Mode.SELF_ROTATION_CW, t_r=LEFT_TURN,
                             d_min=2.0, d_hit=2.5, last_theta=0.0)
    memory, _ = step(rotating, (0.0, 0.0, -0.1), NONE)
    assert memory.mode == Mode.SELF_ROTATION_CW
    assert memory.rotated == pytest.approx(0.1)
    memory, _ = step(memory, (0.0, 0.0, -0.2), ranges_with(s8=0.3))
    assert memory.mode == Mode.OBSTACLE_AVOIDANCE
    assert memory.t_r == LEFT_TURN
    almost = PlannerMemory(mode=Mode.SELF_ROTATION_CW, t_r=LEFT_TURN,
                           d_min=2.0, d_hit=2.5, rotated=2 * math.pi - 0.05,
                           last_theta=0.0)
    memory, _ = step(almost, (0.0, 0.0, -0.1), NONE)
    assert memory.mode == Mode.MOTION_TRACKING


def test_goal_reached_is_final():
    memory, ref = step(PlannerMemory(), (3.0 - 0.01, 0.0, 0.0), NONE)
    assert memory.mode == Mode.GOAL_REACHED
    assert ref == pytest.approx((2.99, 0.0))
    memory, ref = step(memory, (0.0, 0.0, 0.0), ranges_with(s4=0.1))
    assert memory.mode == Mode.GOAL_REACHED
    assert ref == (0.0, 0.0)


def test_an_echo_beyond_the_object_is_not_between_them():
    # The object 0.3 m ahead, a wall echo at 0.4 m from the body edge: the
    # wall lies beyond the object, so the robot keeps tracking...
    near_goal = (GOAL[0] - 0.3, 0.0, 0.0)
    memory, ref = step(PlannerMemory(), near_goal, ranges_with(s4=0.4, s5=0.4))
    assert memory.mode == Mode.MOTION_TRACKING
    assert ref == pytest.approx((near_goal[0] + P.d_n, 0.0))
    # ... and leaves avoidance for tracking at once.
    memory, _ = step(avoiding(0.2, 0.3), near_goal, ranges_with(s8=0.35))
    assert memory.mode == Mode.MOTION_TRACKING
    # An echo nearer than the object is in the way.
    memory, _ = step(PlannerMemory(), near_goal, ranges_with(s4=0.2, s5=0.2))
    assert memory.mode == Mode.OBSTACLE_AVOIDANCE
