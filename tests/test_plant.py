"""DifferentialDrivePlant: eq. (2) integrated exactly over one period."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_adaptive import DifferentialDrivePlant, RobotParams
from drake_adaptive.systems.plant import integrate_arc

B = RobotParams().half_axle


def test_straight_line():
    u, v, theta = integrate_arc((1.0, 2.0, math.pi / 6), 0.2, 0.2, B, 1.0)
    assert u == pytest.approx(1.0 + 0.2 * math.cos(math.pi / 6), abs=1e-12)
    assert v == pytest.approx(2.0 + 0.2 * math.sin(math.pi / 6), abs=1e-12)
    assert theta == pytest.approx(math.pi / 6, abs=1e-15)


def test_turn_in_place_keeps_point_p_fixed():
    # v = 0, ω = (v_r - v_l)/2b = 0.2 / 0.334 rad/s.
    u, v, theta = integrate_arc((0.5, -0.5, 1.0), 0.1, -0.1, B, 2.0)
    assert (u, v) == pytest.approx((0.5, -0.5), abs=1e-12)
    assert theta == pytest.approx(1.0 + 2.0 * 0.2 / (2 * B), abs=1e-12)


def test_quarter_circle_of_known_radius():
    # Radius 0.5 m, a quarter turn in 1 s: ω = π/2, v = ρω.
    omega, rho = math.pi / 2, 0.5
    v_mid = rho * omega
    u, v, theta = integrate_arc((0.0, 0.0, 0.0), v_mid + B * omega,
                                v_mid - B * omega, B, 1.0)
    assert (u, v, theta) == pytest.approx((0.5, 0.5, math.pi / 2), abs=1e-12)


def _run_plant(wheels, pose0, periods, robot=None):
    builder = DiagramBuilder()
    plant = builder.AddSystem(DifferentialDrivePlant(
        robot=robot or RobotParams(), period=0.1, initial_pose=pose0))
    source = builder.AddSystem(ConstantVectorSource(list(wheels)))
    builder.Connect(source.get_output_port(),
                    plant.get_wheel_velocities_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(0.1 * periods)
    context = plant.GetMyContextFromRoot(simulator.get_context())
    return (plant.get_pose_output_port().Eval(context),
            plant.get_applied_wheel_velocities_output_port().Eval(context))


def test_system_applies_one_arc_per_period():
    pose, applied = _run_plant((0.3, 0.1), (0.0, 0.0, 0.2), periods=5)
    expected = (0.0, 0.0, 0.2)
    for _ in range(5):
        expected = integrate_arc(expected, 0.3, 0.1, B, 0.1)
    np.testing.assert_allclose(pose, expected, atol=1e-12)
    np.testing.assert_allclose(applied, (0.3, 0.1))


def test_wheel_speeds_are_clipped_to_v_max():
    pose, applied = _run_plant((1.0, -3.0), (0.0, 0.0, 0.0), periods=1)
    np.testing.assert_allclose(applied, (0.4, -0.4))
    expected = integrate_arc((0.0, 0.0, 0.0), 0.4, -0.4, B, 0.1)
    np.testing.assert_allclose(pose, expected, atol=1e-12)


def test_default_plant_moves_with_the_paper_axle_and_wheel_limit():
    """Eq. (13)'s b = 0.167 m and v_max = 0.4 m/s as the default plant
    drives them (not the defaults read back): a turn in place at ±0.2 m/s
    turns 0.2·0.1/b per period, and a command of ±1 m/s is clipped to
    ±0.4 m/s."""
    builder = DiagramBuilder()
    plant = builder.AddSystem(DifferentialDrivePlant())
    source = builder.AddSystem(ConstantVectorSource([0.2, -0.2]))
    builder.Connect(source.get_output_port(),
                    plant.get_wheel_velocities_input_port())
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(0.1)
    context = plant.GetMyContextFromRoot(simulator.get_context())
    theta = plant.get_pose_output_port().Eval(context)[2]
    # Right wheel forward: counterclockwise, ω = (v_r - v_l) / 2b.
    assert theta == pytest.approx(0.2 * 0.1 / 0.167, abs=1e-15)
    pose, applied = _run_plant((1.0, -1.0), (0.0, 0.0, 0.0), periods=1)
    np.testing.assert_allclose(applied, (0.4, -0.4))
