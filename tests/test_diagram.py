"""The assembled diagram: names, ports, and the planner's view of the world."""

import re

import numpy as np
from pydrake.systems.analysis import Simulator

from drake_adaptive import (
    AdaptivePathPlanner, ControllerParams, DifferentialDrivePlant,
    PIController, PlannerParams, RobotParams, Scenario, SonarParams,
    SonarRing, build_diagram, load_scenario, simulate)
from drake_adaptive.loop.diagram import robot_system

from conftest import SCENARIOS


def test_every_system_builds_with_no_arguments():
    for system in (DifferentialDrivePlant(), SonarRing(),
                   AdaptivePathPlanner(), PIController()):
        system.CreateDefaultContext()


def test_build_diagram_names_its_parts():
    diagram = build_diagram(load_scenario(SCENARIOS / "fig7_four_squares.yaml"))
    for name in ("pose_log", "mode_log", "ranges_log", "wheel_log"):
        diagram.GetSubsystemByName(name)
    for name in ("plant", "sonar", "planner", "controller", "goal"):
        robot_system(diagram, name)
    for port in ("pose", "mode", "ranges", "reference", "wheel_velocities"):
        assert diagram.HasOutputPort(port)


def test_planner_sees_only_its_ports():
    planner = AdaptivePathPlanner()
    inputs = [planner.get_input_port(i).get_name()
              for i in range(planner.num_input_ports())]
    outputs = [planner.get_output_port(i).get_name()
               for i in range(planner.num_output_ports())]
    assert inputs == ["pose", "ranges", "goal"]
    assert outputs == ["reference", "mode"]


def test_start_index_picks_the_initial_pose():
    scenario = load_scenario(SCENARIOS / "fig7_four_squares.yaml")
    diagram = build_diagram(scenario, start_index=2)
    context = diagram.CreateDefaultContext()
    np.testing.assert_allclose(
        diagram.GetOutputPort("pose").Eval(context), scenario.starts[2])


def test_goal_is_an_input_the_caller_may_drive():
    # The same world with the object moved: the run ends at the new goal.
    scenario = Scenario(name="open", goal=[1.0, 0.5],
                        starts=[[0.0, 0.0, 0.0]], obstacles=[], t_max=200.0)
    result = simulate(scenario)
    assert result.outcome == "reached"
    assert np.hypot(result.end_pose[0] - 1.0, result.end_pose[1] - 0.5) \
        <= scenario.planner.goal_tolerance
    # An open world: pure motion tracking, d_n per period at 0.04 m/s.
    assert result.sim_time == __import__("pytest").approx(
        (np.hypot(1.0, 0.5) - 0.05) / 0.04, rel=0.1)


def test_parameters_from_the_scenario_reach_the_systems():
    scenario = Scenario(name="p", goal=[1.0, 0.0], starts=[[0, 0, 0]],
                        robot=RobotParams(v_max=0.3),
                        sonar=SonarParams(max_range=0.5),
                        planner=PlannerParams(d_n=0.008),
                        controller=ControllerParams(kp_heading=4.0))
    diagram = build_diagram(scenario)
    assert robot_system(diagram, "planner").params.d_n == 0.008
    assert robot_system(diagram, "sonar").sonar.max_range == 0.5
    assert robot_system(diagram, "plant").robot.v_max == 0.3
    simulator = Simulator(diagram)
    simulator.AdvanceTo(1.0)
    pose = diagram.GetOutputPort("pose").Eval(simulator.get_context())
    # d_n = 8 mm per 0.1 s: about 8 cm/s once under way.
    assert 0.05 < pose[0] < 0.09


def test_planner_refuses_a_ring_it_cannot_read():
    import pytest
    with pytest.raises(ValueError, match="eight sonars"):
        AdaptivePathPlanner(sonar=SonarParams(angles_deg=[-90, 0, 90]))


def test_a_named_robot_is_one_box_with_its_parts_noise_and_logs():
    from pydrake.systems.framework import DiagramBuilder
    from drake_adaptive import add_adaptive_robot
    from drake_adaptive.systems.noise import NoiseParams
    builder = DiagramBuilder()
    robot = add_adaptive_robot(
        builder, name="r", start=[0, 0, 0], goal=[1, 0], log=True,
        noise=NoiseParams(range_sigma=0.01, drift_distance=0.01, seed=1))
    diagram = builder.Build()
    names = {s.get_name() for s in diagram.GetSystems()}
    assert names == {"r"} | {f"r_{part}" for part in (
        "pose_log", "mode_log", "ranges_log", "wheel_log", "goal_log")}
    assert robot.diagram is diagram.GetSubsystemByName("r")
    assert {s.get_name() for s in robot.diagram.GetSystems()} == {
        "plant", "sonar", "planner", "controller", "goal", "odometry",
        "range_noise"}
    # One box per robot at depth 1.
    boxes = re.findall(r"name=(\w+)", diagram.GetGraphvizString(max_depth=1))
    assert sorted(boxes) == sorted(["r", "r_pose_log", "r_mode_log",
                                    "r_ranges_log", "r_wheel_log",
                                    "r_goal_log"])
    assert set(robot.logs) == {"pose_log", "mode_log", "ranges_log",
                               "wheel_log", "goal_log"}
    # The planner and controller read the odometry, the sonar the truth.
    odometry = robot.diagram.GetSubsystemByName("odometry")
    context = diagram.CreateDefaultContext()
    simulator = Simulator(diagram, context)
    simulator.AdvanceTo(20.0)
    true = robot.pose.Eval(robot.diagram.GetMyContextFromRoot(context))
    seen = odometry.get_output_port().Eval(
        odometry.GetMyContextFromRoot(context))
    planner_seen = robot.planner.get_pose_input_port().Eval(
        robot.planner.GetMyContextFromRoot(context))
    np.testing.assert_array_equal(planner_seen, seen)
    assert not np.array_equal(seen, true)
    np.testing.assert_array_equal(robot.logs["pose_log"].FindLog(
        context).data()[:, -1], true)


def test_build_diagram_with_noise_puts_odometry_between_plant_and_planner():
    scenario = load_scenario(SCENARIOS / "fig8_u_shapes.yaml")
    scenario.noise.drift_distance = 0.02
    scenario.noise.seed = 3
    diagram = build_diagram(scenario)
    robot_system(diagram, "odometry")
    with __import__("pytest").raises(RuntimeError):
        robot_system(diagram, "range_noise")
