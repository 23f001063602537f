"""``extended``'s stopping rule where a body could sweep between two
samples into what the rule had braked for: a turn asked while braking
with no room left. It comes from the plant's one-factor wheel ramp
(``DifferentialDrivePlant``): the wheel whose speed changes most sets the
pace of both."""

import math

import numpy as np
import pytest

from drake_adaptive.mode import Mode
from drake_adaptive.params import RobotParams, SonarParams
from drake_adaptive.planners.extended import MIN_STEP, paced_step
from drake_adaptive.systems.plant import DifferentialDrivePlant

D_E = 0.65


def _roll_out(moving, command, robot):
    """P's travel until it stands, and the heading at the end of the last
    period it moved in, for a plant rolling straight at ``moving`` and
    then commanded ``command`` [v_r, v_l]."""
    plant = DifferentialDrivePlant(robot=robot)
    context = plant.CreateDefaultContext()
    context.SetDiscreteState(np.array([0.0, 0.0, 0.0, moving, moving]))
    plant.get_wheel_velocities_input_port().FixValue(context, command)
    path = 0.0
    for _ in range(100):
        before = context.get_discrete_state_vector().CopyToVector()
        update = plant.EvalUniquePeriodicDiscreteUpdate(context)
        context.SetDiscreteState(update.get_vector(0).CopyToVector())
        after = context.get_discrete_state_vector().CopyToVector()
        if abs(after[3] + after[4]) < 1e-12:
            return path, before[2]
        path += math.hypot(*(after[:2] - before[:2]))
    raise AssertionError("the plant never stood")


# --- A turn asked while braking with no room left --------------------------

def _pace(ranges, *, moving, reference):
    return paced_step((0.0, 0.0, 0.0), ranges, (10.0, 0.0),
                      Mode.MOTION_TRACKING, reference, last_speed=moving,
                      moving=moving, v_max=0.4, brake=1.0, dt=0.1,
                      margin=0.05, body=0.2, sonar=SonarParams())


def test_with_no_room_left_a_rolling_robot_brakes_straight():
    """An echo 0.05 m ahead (no room: the rule allows 0) while the robot
    still rolls at 0.09 m/s and the reference lies 20° left (below the
    sharp turn): the step is MIN_STEP straight ahead, so that no turn
    slows the braking. Standing, the same step turns towards the
    reference. The old rule (the reference at its bearing) fails the
    first assertion."""
    near = [D_E] * 3 + [0.05, 0.05] + [D_E] * 3
    left = (math.cos(math.radians(20.0)), math.sin(math.radians(20.0)))
    speed, ref = _pace(near, moving=0.09, reference=left)
    assert speed == 0.0 and ref[1] == 0.0
    assert ref[0] == pytest.approx(MIN_STEP)
    speed, ref = _pace(near, moving=0.0, reference=left)
    assert speed == 0.0 and ref[1] > 0.0


def test_a_turn_asked_while_braking_brakes_slower():
    """Why: the plant ramps both wheels by one factor, so braking from
    0.09 m/s while told to turn at 45° of bearing (the controller's
    kp_heading · α, 2 rad/s at the wheels' ±b·ω) carries P farther than
    braking straight (what the stopping rule's room was checked for):
    about 1.2 cm against none within the period."""
    robot = RobotParams(a_max=1.0)
    omega = 2.0 * math.radians(45.0)
    b = robot.half_axle
    turning, _ = _roll_out(0.09, [b * omega, -b * omega], robot)
    straight, _ = _roll_out(0.09, [0.0, 0.0], robot)
    assert straight == pytest.approx(0.0, abs=1e-9)  # a·dt > 0.09 m/s
    assert turning > 0.01
