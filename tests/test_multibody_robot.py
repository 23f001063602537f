"""MultibodyPlant robots: a user's own SDFormat robot driven by
``add_adaptive_robot(plant=...)`` and judged without counting itself; the
shipped model read right; the hold at the planner's period; the
multibody robot of ``build_diagram`` next to the kinematic one. Runs are
kept to a few simulated seconds (the paper runs are docs/multibody.md's)."""

import math

import numpy as np
import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

import drake_adaptive as da
from drake_adaptive.loop import multibody_robot

pytestmark = pytest.mark.slow  # MultibodyPlant runs at 1 ms steps

# A user's robot, unlike the shipped one: the chassis is called "base" and
# its frame is 5 cm behind the axle; sphere wheels of r = 6 cm, b = 12 cm;
# one rear caster; the right wheel's joint axis points right, so that a
# positive rate drives that wheel backwards.
USER_ROBOT = """<?xml version="1.0"?>
<sdf version="1.9">
  <model name="my_robot">
    <link name="base">
      <pose>0 0 0.061 0 0 0</pose>
      <inertial><pose>-0.03 0 0.05 0 0 0</pose><mass>4.0</mass>
        <inertia><ixx>0.03</ixx><iyy>0.04</iyy><izz>0.05</izz>
          <ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia></inertial>
      <collision name="shell"><pose>-0.03 0 0.09 0 0 0</pose>
        <geometry><box><size>0.3 0.2 0.12</size></box></geometry>
      </collision>
      <collision name="caster"><pose>-0.15 0 -0.031 0 0 0</pose>
        <geometry><sphere><radius>0.03</radius></sphere></geometry>
        <surface><friction><ode><mu>0.01</mu><mu2>0.01</mu2></ode>
        </friction></surface>
      </collision>
    </link>
    <link name="wheel_r">
      <pose>0.05 -0.12 0.061 0 0 0</pose>
      <inertial><mass>0.3</mass><inertia><ixx>4.3e-4</ixx><iyy>4.3e-4</iyy>
        <izz>4.3e-4</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia>
      </inertial>
      <collision name="tyre">
        <geometry><sphere><radius>0.06</radius></sphere></geometry>
      </collision>
    </link>
    <link name="wheel_l">
      <pose>0.05 0.12 0.061 0 0 0</pose>
      <inertial><mass>0.3</mass><inertia><ixx>4.3e-4</ixx><iyy>4.3e-4</iyy>
        <izz>4.3e-4</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia>
      </inertial>
      <collision name="tyre">
        <geometry><sphere><radius>0.06</radius></sphere></geometry>
      </collision>
    </link>
    <joint name="right" type="revolute"><parent>base</parent>
      <child>wheel_r</child>
      <axis><xyz>0 -1 0</xyz><limit><effort>5</effort></limit></axis>
    </joint>
    <joint name="left" type="revolute"><parent>base</parent>
      <child>wheel_l</child>
      <axis><xyz>0 1 0</xyz><limit><effort>5</effort></limit></axis>
    </joint>
  </model>
</sdf>
"""

# One box beside the way, out of sonar range (0.65 m) from the path but
# not out of the judge's reach, so that the world is not empty to it.
WORLD = da.Scenario(name="beside", goal=[0.8, 0.0], starts=[[0.0, 0.0, 0.0]],
                    obstacles=[da.Box(center=[0.5, 1.0], size=[0.3, 0.3])],
                    t_max=60.0)


def test_users_own_robot_is_driven_by_one_call_and_not_judged_as_itself():
    # The user's glue, as docs/embedding.md shows it: 8 lines.
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=1e-3)
    da.add_scenario_world(builder, WORLD, plant=plant, scene_graph=scene_graph)
    da.add_floor(plant)
    Parser(plant).AddModelsFromString(USER_ROBOT, "sdf")
    plant.Finalize()
    robot = da.add_adaptive_robot(
        builder, name="mine", start=[0.0, 0.0, 0.0], goal=[0.8, 0.0],
        plant=plant, scene_graph=scene_graph, chassis="base",
        wheel_joints=("right", "left"), drive=da.WheelDriveParams(),
        log=True)
    (result,) = da.simulate_robots(builder.Build(), [robot], t_max=40.0)

    assert robot.robot_params.wheel_radius == pytest.approx(0.06)
    assert robot.robot_params.half_axle == pytest.approx(0.12)
    assert isinstance(robot.sonar, da.SceneGraphSonarRing)
    assert result.outcome == "reached", result.reason
    # Its own shell (which crosses the sonar plane) was not an echo, nor
    # the floor: nothing but the box is within range at the start.
    assert np.all(result.ranges[0] == da.SonarParams().max_range)
    # The judged disc is the shell's reach from P (its rear corners,
    # 0.23 m behind and 0.1 m aside), not the default 0.2 m.
    reach = math.hypot(0.23, 0.1)
    assert robot.robot_params.body_radius == pytest.approx(reach)
    # The box counts (finite clearance: its face is 0.85 m off the path),
    # the robot itself does not.
    assert 0.8 - reach < result.min_clearance < 0.9 - reach
    assert math.dist(result.end_pose[:2], [0.8, 0.0]) <= 0.05


def test_the_shipped_model_is_read_as_eq_13s_robot():
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=1e-3)
    da.add_robot_model(plant, name="robot")
    plant.Finalize()
    base = multibody_robot.read_wheel_base(plant, scene_graph=scene_graph)
    robot = da.RobotParams()
    assert base.wheel_radius == pytest.approx(robot.wheel_radius)
    assert base.half_axle == pytest.approx(robot.half_axle)
    assert base.offset == pytest.approx((0.0, 0.0))
    assert base.heading_offset == pytest.approx(0.0)
    assert base.signs == (1.0, 1.0)


def _user_plant():
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=1e-3)
    Parser(plant).AddModelsFromString(USER_ROBOT, "sdf")
    plant.Finalize()
    return builder, plant, scene_graph


def test_the_users_plant_is_changed_only_when_asked():
    # Wheel actuators without gains: refused, one line naming the first.
    builder, plant, scene_graph = _user_plant()
    with pytest.raises(ValueError) as raised:
        da.add_adaptive_robot(builder, name="mine", start=[0, 0, 0],
                              goal=[1, 0], plant=plant,
                              scene_graph=scene_graph, chassis="base",
                              wheel_joints=("right", "left"))
    assert "\n" not in str(raised.value)
    assert "actuator 'right' has no velocity gain" in str(raised.value)
    assert not plant.get_joint_actuator(
        plant.GetJointActuatorIndices()[0]).has_controller()
    # drive= asks: the gains are set; the start stays out of the model.
    builder, plant, scene_graph = _user_plant()
    chassis = plant.GetBodyByName("base")
    before = plant.GetDefaultFloatingBaseBodyPose(chassis)
    robot = da.add_adaptive_robot(
        builder, name="mine", start=[1.0, 2.0, 0.5], goal=[3, 0],
        plant=plant, scene_graph=scene_graph, chassis="base",
        wheel_joints=("right", "left"), drive=da.WheelDriveParams(damping=7),
        log=True)
    assert [plant.get_joint_actuator(i).get_controller_gains().d
            for i in plant.GetJointActuatorIndices()] == [7.0, 7.0]
    assert plant.GetDefaultFloatingBaseBodyPose(chassis).IsExactlyEqualTo(
        before)
    # ... and in the context the judge runs.
    (result,) = da.simulate_robots(builder.Build(), [robot], t_max=0.2)
    np.testing.assert_allclose(result.poses[0], [1.0, 2.0, 0.5], atol=1e-9)
    # Asked (default_pose=True): the model's default pose is the start.
    builder, plant, scene_graph = _user_plant()
    da.add_adaptive_robot(
        builder, name="mine", start=[1.0, 2.0, 0.5], goal=[3, 0],
        plant=plant, scene_graph=scene_graph, chassis="base",
        wheel_joints=("right", "left"), drive=da.WheelDriveParams(),
        default_pose=True)
    assert not plant.GetDefaultFloatingBaseBodyPose(
        plant.GetBodyByName("base")).IsExactlyEqualTo(before)


def test_the_user_robots_wheel_signs_and_point_p_are_read():
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=1e-3)
    Parser(plant).AddModelsFromString(USER_ROBOT, "sdf")
    plant.Finalize()
    base = multibody_robot.read_wheel_base(
        plant, scene_graph=scene_graph, chassis="base",
        wheel_joints=("right", "left"))
    assert base.signs == (-1.0, 1.0)
    assert base.offset == pytest.approx((0.05, 0.0))
    assert base.wheel_radius == pytest.approx(0.06)


@pytest.mark.parametrize("problem, kwargs, match", [
    ("unfinalized", {}, "Finalize"),
    ("no such joint", {"wheel_joints": ("a", "b")}, "no joint named 'a'"),
    ("wrong r", {"robot": da.RobotParams(wheel_radius=0.2)},
     "robot.wheel_radius"),
])
def test_a_robot_that_cannot_be_read_is_a_value_error(problem, kwargs, match):
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=1e-3)
    da.add_robot_model(plant)
    if problem != "unfinalized":
        plant.Finalize()
    with pytest.raises(ValueError, match=match):
        da.add_adaptive_robot(builder, name="r", start=[0, 0, 0],
                              goal=[1, 0], plant=plant,
                              scene_graph=scene_graph, **kwargs)


def test_a_continuous_plant_is_refused_by_the_drive():
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.0)
    da.add_robot_model(plant)
    plant.Finalize()
    with pytest.raises(ValueError, match="discrete"):
        da.add_adaptive_robot(builder, name="r", start=[0, 0, 0],
                              goal=[1, 0], plant=plant,
                              scene_graph=scene_graph)


def test_multibody_robot_drives_at_the_papers_speed_like_the_kinematic_one():
    """The first 12 s of fig. 7 S2 (1 s straight at the object, then
    along the first box): the robot on its wheels drives the paper's
    0.04 m/s, travels as far as the kinematic robot and ends within 3 cm
    of it. Catches a missing hold (the robot crawls) and a wrong wheel
    sign (it turns or backs away)."""
    scenario = da.paper_scenarios()[0]
    kinematic, multibody = (da.simulate(scenario, 1, t_max=12.0, robot=kind)
                            for kind in ("kinematic", "multibody"))
    assert multibody.outcome == "timeout"
    assert multibody.path_length == pytest.approx(kinematic.path_length,
                                                  rel=0.05)
    assert math.dist(multibody.end_pose[:2], kinematic.end_pose[:2]) < 0.03
    # The encoders while tracking straight (mode 0): both wheels at the
    # speed law's kp_distance * d_n = 0.04 m/s.
    assert list(multibody.modes[:10]) == [0] * 10
    np.testing.assert_allclose(multibody.wheel_velocities[5:10],
                               np.full((5, 2), 0.04), atol=0.002)


def test_multibody_diagram_names_let_drake_visualizers_find_the_plant():
    """AddDefaultVisualization looks for a MultibodyPlant named "plant"."""
    from pydrake.geometry import Meshcat
    from pydrake.multibody.plant import MultibodyPlant
    from pydrake.visualization import AddDefaultVisualization
    scenario = da.paper_scenarios()[0]
    diagram = da.build_diagram(scenario, 0, robot="multibody")
    assert isinstance(diagram.GetSubsystemByName("plant"), MultibodyPlant)
    builder = DiagramBuilder()
    _, scene_graph = da.add_scenario_world(builder, scenario)
    da.add_adaptive_robot(builder, name="robot", start=scenario.starts[0],
                          goal=scenario.goal, scene_graph=scene_graph)
    AddDefaultVisualization(builder, meshcat=Meshcat())
    builder.Build()


def test_simulate_robots_takes_a_simulator_config():
    """Drake's SimulatorConfig reaches the Simulator: a real-time rate
    holds a 2 s run to at least 2 s / 10 of wall time (unthrottled it
    takes a few hundredths)."""
    from pydrake.systems.analysis import SimulatorConfig
    scenario = da.paper_scenarios()[0]
    result = da.simulate(scenario, 0, t_max=2.0, simulator_config=(
        SimulatorConfig(target_realtime_rate=10.0)))
    assert result.wall_time >= 0.19
    with pytest.raises(ValueError, match="SimulatorConfig"):
        da.simulate(scenario, 0, t_max=2.0, simulator_config={"rate": 1})
    # simulate_robots too (its own path to the Simulator).
    from pydrake.systems.framework import DiagramBuilder
    builder = DiagramBuilder()
    robot = da.add_adaptive_robot(builder, name="r", start=[0.0, 0.0, 0.0],
                                  goal=[3.0, 0.0], log=True)
    (result,) = da.simulate_robots(builder.Build(), [robot], t_max=2.0,
                                   simulator_config=SimulatorConfig(
                                       target_realtime_rate=10.0))
    assert result.wall_time >= 0.19


@pytest.mark.parametrize("kind", da.planner_names())
def test_every_planner_tells_the_goal_its_memory_belongs_to(kind):
    planner = da.make_planner(kind)
    context = planner.CreateDefaultContext()
    assert all(math.isnan(x) for x in planner.memory_goal(context))
    planner.get_pose_input_port().FixValue(context, [1.0, 1.0, 0.0])
    planner.get_ranges_input_port().FixValue(context, [0.65] * 8)
    planner.get_goal_input_port().FixValue(context, [1.0, 3.0])
    planner.ExecuteForcedEvents(context)
    assert planner.memory_goal(context) == (1.0, 3.0)
    assert planner.memory(context) is not None


def test_simulate_cli_drives_the_multibody_robot_live_in_meshcat(
        capsys, monkeypatch):
    """``simulate --robot multibody --meshcat`` for 3 s of one start (the
    full paper runs are docs/multibody.md's measurement). The view that
    stays after the runs until Ctrl-C is tests/test_animation.py's: here
    the viewing ends at once, with its own status (0)."""
    from drake_adaptive.cli import main, runs
    viewed = []
    monkeypatch.setattr(runs, "_keep_serving", lambda: viewed.append(1) or 0)
    path = da.paper_scenario_paths()[0]
    for robot in ("multibody", "kinematic"):
        code = main(["simulate", str(path), "--start", "2", "--robot", robot,
                     "--meshcat", "--realtime-rate", "0", "--t-max", "3",
                     "--json", "--quiet"])
        out, err = capsys.readouterr()
        # A viewing session's status, not the run's (a timeout here).
        assert code == 0 and len(viewed) == (1 if robot == "multibody"
                                              else 2)
        assert "Meshcat: http://" in err
        row = __import__("json").loads(out.splitlines()[0])
        assert row["outcome"] == "timeout"
        assert 0.08 < row["path_length"] < 0.13  # 3 s at 0.04 m/s


def test_worlds_compose_into_the_callers_plant():
    """The SDF world goes into the caller's plant, unfinalized, so that a
    robot can join it; the caller finalizes."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=1e-3)
    da.add_sdf_world(builder, da.sdf_world_path("fig10_mixed_shapes"),
                     plant=plant, scene_graph=scene_graph)
    assert not plant.is_finalized()
    da.add_floor(plant)
    instance = da.add_robot_model(plant, name="robot")
    plant.Finalize()
    robot = da.add_adaptive_robot(builder, name="r", start=[0.5, 0.5, 0.785],
                                  goal=[5.0, 5.0], plant=plant,
                                  scene_graph=scene_graph)
    assert robot.model_instance == instance
    builder.Build()
    with pytest.raises(ValueError, match="already finalized"):
        da.add_scenario_world(builder, WORLD, plant=plant,
                              scene_graph=scene_graph)
    with pytest.raises(ValueError, match="give both"):
        da.add_scenario_world(DiagramBuilder(), WORLD, plant=plant)


def test_an_unnamed_kinematic_robot_beside_a_world_plant_is_its_own_box():
    """The world's plant is "plant" (Drake's name), as is the kinematic
    robot's plant: inside the robot's sub-Diagram ("robot") the two names
    no longer meet; a second robot of the same name is refused before
    Drake would end the interpreter at Build()."""
    builder = DiagramBuilder()
    _, scene_graph = da.add_scenario_world(builder, WORLD)
    robot = da.add_adaptive_robot(builder, name="", start=[0, 0, 0],
                                  goal=[1, 0], scene_graph=scene_graph)
    assert robot.diagram.get_name() == "robot"
    with pytest.raises(ValueError, match="already has a system named "
                       "'robot'"):
        da.add_adaptive_robot(builder, name="", start=[0, 0, 0],
                              goal=[1, 0], scene_graph=scene_graph)
    diagram = builder.Build()
    assert diagram.GetSubsystemByName("plant") is not robot.plant


def test_planar_pose_counts_whole_turns_and_offsets_p():
    """θ is not wrapped (the judge's spin rule reads whole turns), and P is
    the chassis point ``offset``, turned with the chassis."""
    from pydrake.math import RigidTransform, RollPitchYaw
    pose = da.PlanarBodyPose(body_index=1, offset=(0.05, 0.0),
                             heading_offset=0.0, period=0.1)
    # Two and a half turns so far; the chassis' yaw reads -π + 0.1.
    X = RigidTransform(RollPitchYaw(0.0, 0.0, -math.pi + 0.1), [1.0, 2.0, 0.1])
    u, v, theta = pose.planar_pose(X, last_theta=5.0 * math.pi - 0.05)
    assert theta == pytest.approx(5.0 * math.pi + 0.1)
    assert (u, v) == pytest.approx((1.0 + 0.05 * math.cos(theta),
                                    2.0 + 0.05 * math.sin(theta)))


def test_a_world_of_many_obstacles_stands_on_a_box_floor_the_robot_ignores():
    # Drake crashes (segmentation fault) at the first Context of a plant
    # whose HalfSpace floor shares the world body with some hundred
    # anchored geometries, as a BARN world's cylinders: such a world gets a
    # box floor, excluded from the sonar and the judge like the half space.
    from pydrake.geometry import Box as BoxShape, HalfSpace
    from drake_adaptive.loop.diagram import HALFSPACE_FLOOR_MAX
    many = da.Scenario(
        name="many", goal=[0.0, 3.0], starts=[[0.0, 0.0, math.pi / 2]],
        obstacles=[da.Circle(center=[-1.0 - 0.2 * (k % 10), 0.2 * (k // 10)],
                             radius=0.075)
                   for k in range(2 * HALFSPACE_FLOOR_MAX + 20)], t_max=10.0)
    diagram = da.build_diagram(many, robot="multibody")
    diagram.CreateDefaultContext()
    plant = diagram.GetSubsystemByName("plant")
    inspector = diagram.GetSubsystemByName("scene_graph").model_inspector()
    floors = [g for g in plant.GetCollisionGeometriesForBody(
        plant.world_body()) if inspector.GetName(g) == "floor"]
    assert len(floors) == 1
    assert isinstance(inspector.GetShape(floors[0]), BoxShape)
    instance = plant.GetModelInstanceByName("robot")
    assert floors[0] in multibody_robot.excluded_geometry_ids(
        plant, diagram.GetSubsystemByName("scene_graph"), instance)
    # A paper world keeps its half space (and so its runs).
    paper = da.build_diagram(da.paper_scenarios()[0], robot="multibody")
    plant = paper.GetSubsystemByName("plant")
    inspector = paper.GetSubsystemByName("scene_graph").model_inspector()
    assert any(isinstance(inspector.GetShape(g), HalfSpace)
               for g in plant.GetCollisionGeometriesForBody(
                   plant.world_body()))


def _shipped_robot_on_a_floor(command):
    """The shipped robot on the floor, its drive fed by a constant source
    (``command`` [v_r, v_l]); returns (diagram, source, pose, drive)."""
    from pydrake.systems.primitives import ConstantVectorSource
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=1e-3)
    da.add_floor(plant)
    da.add_robot_model(plant, name="robot")
    plant.Finalize()
    base = multibody_robot.read_wheel_base(plant, scene_graph=scene_graph)
    pose, drive = multibody_robot.add_multibody_drive(
        builder, plant=plant, base=base,
        model_instance=base.chassis.model_instance(), start=[0.0, 0.0, 0.0],
        robot=multibody_robot.robot_params_for(base), period=0.1,
        export=False)
    source = builder.AddSystem(ConstantVectorSource(list(command)))
    builder.Connect(source.get_output_port(),
                    drive.get_wheel_velocities_input_port())
    return builder.Build(), source, pose, drive


def test_the_multibody_robot_stops_within_what_the_stopping_rule_plans():
    # The stopping rule of extended plans v·Δt + v²/(2a) from a reading to
    # standstill, a = EXTENDED_A_MAX: at 0.4 m/s 0.04 m while the command
    # waits for the next period (both robots alike: the drive holds it),
    # then 0.08 m of braking. The shipped robot's wheels lock within a few
    # ms and its tyres skid the chassis to a stop in 0.018 m (some
    # 4.5 m/s²): the rule's braking holds for it with room to spare. What
    # the plant does not have is the kinematic plant's ramp of a_max·Δt a
    # period: a full reversal of the wheels (0.8 m/s) is there within one
    # period, not eight.
    from drake_adaptive.params import EXTENDED_A_MAX
    from pydrake.systems.analysis import Simulator
    diagram, source, pose, drive = _shipped_robot_on_a_floor([0.4, 0.4])
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    simulator.AdvanceTo(1.0)
    moving = pose.get_pose_output_port().Eval(
        pose.GetMyContextFromRoot(context))[0]
    source.get_mutable_source_value(
        source.GetMyMutableContextFromRoot(context)).SetFromVector([0.0, 0.0])
    simulator.AdvanceTo(1.6)
    stopped = pose.get_pose_output_port().Eval(
        pose.GetMyContextFromRoot(context))[0]
    braking = stopped - moving
    assert 0.005 < braking < 0.4 ** 2 / (2.0 * EXTENDED_A_MAX) / 2.0
    # A full reversal of the wheels, from +0.4 to -0.4 m/s, in one period.
    source.get_mutable_source_value(
        source.GetMyMutableContextFromRoot(context)).SetFromVector(
            [0.4, -0.4])
    simulator.AdvanceTo(2.0)
    source.get_mutable_source_value(
        source.GetMyMutableContextFromRoot(context)).SetFromVector(
            [-0.4, 0.4])
    simulator.AdvanceTo(2.1)
    applied = drive.get_applied_wheel_velocities_output_port().Eval(
        drive.GetMyContextFromRoot(context))
    assert applied == pytest.approx([-0.4, 0.4], abs=0.01)
