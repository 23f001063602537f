"""PIController: the laws it applies per mode, and its bounds."""

import math
import pathlib
import random

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource

from drake_adaptive import (
    AdaptivePathPlanner, ControllerParams, DifferentialDrivePlant, Mode,
    PIController, PlannerParams, RobotParams, SonarRing, load_scenario)
from drake_adaptive.loop.robots import connect_loop

ROOT = pathlib.Path(__file__).resolve().parent.parent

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
    speed = gains.distance_gain() * 0.3
    omega = gains.kp_heading * math.pi / 4
    assert v_r / v_l == pytest.approx((speed + ROBOT.half_axle * omega)
                                      / (speed - ROBOT.half_axle * omega))


class PeakProbe(LeafSystem):
    """A pass-through between controller and plant that keeps the largest
    |wheel speed| the plant was fed (test-only state on the probe)."""

    def __init__(self):
        super().__init__()
        self.peak, self.calls = 0.0, 0
        self._input = self.DeclareVectorInputPort("commanded", 2)
        self._output = self.DeclareVectorOutputPort("commanded", 2,
                                                    self._calc)

    def _calc(self, context, output):
        value = self._input.Eval(context)
        self.peak = max(self.peak, float(np.abs(value).max()))
        self.calls += 1
        output.SetFromVector(value)


def test_controller_saturates_before_the_plant_along_a_paper_run():
    """The wheel limit is the controller's own doing: the speeds it feeds
    the plant (before the plant's clip) stay within ±v_max along a whole
    paper run, with stiff heading gains (kp = ki = 5, which
    ``ControllerParams`` notes make the wheels chatter between ±v_max in
    obstacle avoidance) so that the limit is reached."""
    scenario = load_scenario(ROOT / "scenarios" / "fig9_cluttered_maze.yaml")
    scenario.controller.kp_heading = scenario.controller.ki_heading = 5.0
    builder = DiagramBuilder()
    plant = builder.AddSystem(DifferentialDrivePlant(
        robot=scenario.robot, initial_pose=scenario.starts[0]))
    sonar = builder.AddSystem(SonarRing(obstacles=scenario.obstacles,
                                        sonar=scenario.sonar))
    planner = builder.AddSystem(AdaptivePathPlanner(
        params=scenario.planner, sonar=scenario.sonar))
    pi = builder.AddSystem(PIController(
        controller=scenario.controller, robot=scenario.robot,
        planner=scenario.planner))
    probe = builder.AddSystem(PeakProbe())
    goal = builder.AddSystem(ConstantVectorSource(scenario.goal))
    connect_loop(builder, plant=plant, sonar=sonar, planner=planner,
                 controller=pi, command=probe.get_input_port())
    builder.Connect(probe.get_output_port(),
                    plant.get_wheel_velocities_input_port())
    builder.Connect(goal.get_output_port(), planner.get_goal_input_port())
    Simulator(builder.Build()).AdvanceTo(120.0)
    v_max = scenario.robot.v_max
    assert probe.calls >= 1200
    # The run saturates (else this shows nothing), within the limit.
    assert probe.peak == pytest.approx(v_max, abs=1e-9)
    assert probe.peak <= v_max * (1 + 1e-12)


@pytest.mark.parametrize("period", [0.1, 0.05, 0.02])
def test_the_distance_gain_follows_the_period(period):
    """A reference one planned step ahead (v·Δt) drives at v at any common
    period: kp = 1/Δt unless kp_distance is set (a fixed 10 drove at a half
    or a fifth of it at 0.05 s or 0.02 s)."""
    gains = ControllerParams(period=period)
    c = PIController(controller=gains,
                     planner=PlannerParams(dt=period))
    v_r, v_l, saturated = c.command(Mode.MOTION_TRACKING, (0.0, 0.0, 0.0),
                                    (0.3 * period, 0.0), (0.0, 0.0))
    assert not saturated
    assert (v_r, v_l) == pytest.approx((0.3, 0.3))
    # The paper's value, bit for bit, at the paper's period; a set gain wins.
    assert ControllerParams().distance_gain() == 10.0
    assert ControllerParams(period=period,
                            kp_distance=4.0).distance_gain() == 4.0
