"""PIController: the laws it applies per mode, and its bounds."""

import math
import random

import pytest

from drake_adaptive import (
    ControllerParams, Mode, PIController, PlannerParams, RobotParams)

ROBOT = RobotParams()
V_C = PlannerParams().v_c


def test_self_rotation_uses_eqs_11_and_12():
    c = PIController()
    assert c.command(Mode.SELF_ROTATION_CW, (0, 0, 0), (0, 0), (0, 0))[:2] \
        == (-V_C, V_C)
    assert c.command(Mode.SELF_ROTATION_CCW, (0, 0, 0), (0, 0), (0, 0))[:2] \
        == (V_C, -V_C)


def test_goal_reached_stops():
    c = PIController()
    assert c.command(Mode.GOAL_REACHED, (0, 0, 0), (1, 1), (3, 3))[:2] == (
        0.0, 0.0)


def test_reference_straight_ahead_moves_d_n_per_period():
    c = PIController()
    v_r, v_l, saturated = c.command(Mode.MOTION_TRACKING, (1.0, 1.0, 0.0),
                                    (1.004, 1.0), (0.0, 0.0))
    assert (v_r, v_l) == pytest.approx((0.04, 0.04))
    assert not saturated


def test_reference_abeam_turns_in_place_towards_it():
    c = PIController()
    v_r, v_l, _ = c.command(Mode.OBSTACLE_AVOIDANCE, (0.0, 0.0, 0.0),
                            (0.0, 0.004), (0.0, 0.0))
    assert v_r == pytest.approx(-v_l)
    assert v_r > 0.0
    # kp_heading · π/2 · b = 0.52 m/s, scaled down to v_max.
    assert v_r == pytest.approx(ROBOT.v_max)


def test_reference_behind_does_not_reverse():
    c = PIController()
    v_r, v_l, _ = c.command(Mode.MOTION_TRACKING, (0.0, 0.0, 0.0),
                            (-0.004, 0.0001), (0.0, 0.0))
    assert v_r + v_l == pytest.approx(0.0, abs=1e-12)


def test_commands_never_exceed_v_max():
    c = PIController(controller=ControllerParams(kp_distance=50.0,
                                                 ki_distance=20.0))
    rng = random.Random(4)
    for _ in range(2000):
        pose = (rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-7, 7))
        ref = (pose[0] + rng.uniform(-2, 2), pose[1] + rng.uniform(-2, 2))
        integrals = (rng.uniform(-10, 10), rng.uniform(-10, 10))
        mode = rng.choice(list(Mode))
        v_r, v_l, _ = c.command(mode, pose, ref, integrals)
        assert abs(v_r) <= ROBOT.v_max + 1e-12
        assert abs(v_l) <= ROBOT.v_max + 1e-12


def test_saturation_keeps_the_curvature():
    c = PIController()
    v_r, v_l, saturated = c.command(Mode.MOTION_TRACKING, (0, 0, 0),
                                    (0.3, 0.3), (0.0, 0.0))
    assert saturated
    assert max(abs(v_r), abs(v_l)) == pytest.approx(ROBOT.v_max)
    # Unsaturated ratio: v ± bω with v = kp_d·0.3√2·cos45°, ω = kp_h·π/4.
    gains = ControllerParams()
    speed = gains.kp_distance * 0.3
    omega = gains.kp_heading * math.pi / 4
    assert v_r / v_l == pytest.approx((speed + ROBOT.half_axle * omega)
                                      / (speed - ROBOT.half_axle * omega))
