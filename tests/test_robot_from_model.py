"""A MultibodyPlant robot read from its model: the judged body disc (and
the sonars' ring) from the chassis' collision geometry, or a smaller given
radius refused; the sonar height and the hold as arguments of
add_adaptive_robot."""

import math

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

import drake_adaptive as da
from drake_adaptive.loop import multibody_robot
from drake_adaptive.loop.judge import JudgeCriteria

# A box chassis centred on the axle's midpoint P whose corners reach
# hypot(0.1248, 0.1664) = 0.208 m from P; sphere wheels 0.17 m either
# side; one sphere caster well inside the box's footprint; the wheels'
# velocity gains in the model, as the shipped robot has them (the robot
# sets the plant's gains only when given drive=).
BOX_ROBOT = """<?xml version="1.0"?>
<sdf version="1.9" xmlns:drake="http://drake.mit.edu">
  <model name="box_robot">
    <link name="chassis">
      <pose>0 0 0.06 0 0 0</pose>
      <inertial><mass>4.0</mass>
        <inertia><ixx>0.03</ixx><iyy>0.04</iyy><izz>0.05</izz>
          <ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia></inertial>
      <collision name="shell"><pose>0 0 0.1 0 0 0</pose>
        <geometry><box><size>0.2496 0.3328 0.1</size></box></geometry>
      </collision>
      <collision name="caster"><pose>-0.1 0 -0.03 0 0 0</pose>
        <geometry><sphere><radius>0.03</radius></sphere></geometry>
        <surface><friction><ode><mu>0.01</mu><mu2>0.01</mu2></ode>
        </friction></surface></collision>
    </link>
    <link name="right_wheel"><pose>0 -0.17 0.06 0 0 0</pose>
      <inertial><mass>0.3</mass><inertia><ixx>4e-4</ixx><iyy>4e-4</iyy>
        <izz>4e-4</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia>
      </inertial>
      <collision name="tyre">
        <geometry><sphere><radius>0.06</radius></sphere></geometry>
      </collision></link>
    <link name="left_wheel"><pose>0 0.17 0.06 0 0 0</pose>
      <inertial><mass>0.3</mass><inertia><ixx>4e-4</ixx><iyy>4e-4</iyy>
        <izz>4e-4</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia>
      </inertial>
      <collision name="tyre">
        <geometry><sphere><radius>0.06</radius></sphere></geometry>
      </collision></link>
    <joint name="right_wheel_joint" type="revolute"><parent>chassis</parent>
      <child>right_wheel</child>
      <axis><xyz>0 1 0</xyz><limit><effort>5</effort></limit></axis>
      <drake:controller_gains p="0" d="50"/>
    </joint>
    <joint name="left_wheel_joint" type="revolute"><parent>chassis</parent>
      <child>left_wheel</child>
      <axis><xyz>0 1 0</xyz><limit><effort>5</effort></limit></axis>
      <drake:controller_gains p="0" d="50"/>
    </joint>
  </model>
</sdf>
"""

START, GOAL = [0.0, 0.0, 0.0], [2.0, 0.0]


def _plant(model=BOX_ROBOT):
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder,
                                                     time_step=0.001)
    da.add_floor(plant)
    if model is None:
        da.add_robot_model(plant)
    else:
        Parser(plant).AddModelsFromString(model, "sdf")
    plant.Finalize()
    return builder, plant, scene_graph


def _box_robot(**kwargs):
    builder, plant, scene_graph = _plant()
    arguments = dict(name="r", start=START, goal=GOAL, plant=plant,
                     scene_graph=scene_graph, log=True)
    arguments.update(kwargs)
    return builder, da.add_adaptive_robot(builder, **arguments)


def test_a_box_chassis_gets_the_disc_its_corners_reach():
    _, robot = _box_robot()
    assert robot.robot_params.body_radius == pytest.approx(0.208, abs=1e-12)
    # The sonars sit on that disc (no sonar given) and the judge uses it.
    assert robot.sonar.sonar.mount_radius == robot.robot_params.body_radius
    criteria = JudgeCriteria.for_robot(robot.robot_params)
    assert criteria.body_radius == robot.robot_params.body_radius


def test_a_given_radius_smaller_than_the_chassis_is_refused():
    with pytest.raises(ValueError) as info:
        _box_robot(robot=da.RobotParams(wheel_radius=0.06, half_axle=0.17,
                                        body_radius=0.205))
    message = str(info.value)
    assert message.startswith("robot.body_radius: 0.205 m is smaller than "
                              "the chassis' collision geometry reaches "
                              "from P (0.208 m)") and "\n" not in message


def test_a_larger_given_radius_and_a_given_sonar_are_kept():
    sonar = da.SonarParams(mount_radius=0.1)
    _, robot = _box_robot(robot=da.RobotParams(
        wheel_radius=0.06, half_axle=0.17, body_radius=0.3), sonar=sonar)
    assert robot.robot_params.body_radius == 0.3
    assert robot.sonar.sonar.mount_radius == 0.1


def test_the_shipped_robot_is_its_0_2_m_cylinder():
    builder, plant, scene_graph = _plant(model=None)
    base = multibody_robot.read_wheel_base(plant, scene_graph=scene_graph)
    assert base.body_radius == pytest.approx(0.2, abs=1e-12)
    # Without a SceneGraph nothing can be read: the default stands.
    assert multibody_robot.read_wheel_base(
        plant, wheel_radius=0.0925).body_radius is None


@pytest.mark.parametrize("yaw_deg", [0.0, 30.0, 90.0])
def test_the_planar_bound_of_each_shape_about_p(yaw_deg):
    """chassis_radius on shapes posed off P and turned: a box's farthest
    corner, a sphere's and capsule's centre plus radius, a lying
    cylinder's cap rim, as computed by hand."""
    from pydrake.geometry import Box, Capsule, Cylinder, Sphere
    yaw = math.radians(yaw_deg)
    X = RigidTransform(RotationMatrix.MakeZRotation(yaw), [0.1, 0.05, 0.2])
    lying = RigidTransform(RotationMatrix.MakeXRotation(math.pi / 2),
                           [0.0, 0.0, 0.1])
    P = (0.02, -0.01)
    c = np.array([0.1 - P[0], 0.05 - P[1]])

    def corner_reach(half):
        R = np.array([[math.cos(yaw), -math.sin(yaw)],
                      [math.sin(yaw), math.cos(yaw)]])
        return max(np.hypot(*(c + R @ [a * half[0], b * half[1]]))
                   for a in (-1, 1) for b in (-1, 1))

    cases = [
        (Box(0.2, 0.1, 0.05), X, corner_reach((0.1, 0.05))),
        (Sphere(0.07), X, np.hypot(*c) + 0.07),
        (Capsule(0.03, 0.4), X, np.hypot(*c) + 0.03),  # upright
        # Lying along y (axis z turned to -y): rims at y = ±0.15.
        (Cylinder(0.05, 0.3), lying, max(
            np.hypot(P[0] - x, P[1] - y) for x in (-0.05, 0.05)
            for y in (-0.15, 0.15))),
    ]
    for shape, pose, expected in cases:
        points, margin = multibody_robot._shape_points(shape, pose)
        reach = max(math.hypot(q[0] - P[0], q[1] - P[1])
                    for q in points) + margin
        assert reach == pytest.approx(expected, rel=1e-5), shape


def test_the_sonar_height_reaches_the_scenegraph_sonar():
    _, robot = _box_robot(sonar_height=0.3)
    assert isinstance(robot.sonar, da.SceneGraphSonarRing)
    assert robot.sonar._height == 0.3
    _, default = _box_robot()
    assert default.sonar._height == 0.15


@pytest.mark.parametrize("kwargs, error, words", [
    (dict(sonar_height=0.3, obstacles=[da.Circle(center=[3, 3],
                                                 radius=0.1)]),
     ValueError, "sonar_height is for the SceneGraph sonar"),
    (dict(sonar_height=-1.0), ValueError, "sonar_height must be > 0"),
    (dict(hold="yes"), TypeError, "hold must be True or False"),
])
def test_the_sonar_height_and_hold_are_checked(kwargs, error, words):
    with pytest.raises(error, match=words):
        _box_robot(**kwargs)


def test_hold_false_is_for_a_multibody_robot():
    with pytest.raises(ValueError, match="hold=False is for a "
                       "MultibodyPlant robot"):
        da.add_adaptive_robot(DiagramBuilder(), name="r", start=START,
                              goal=GOAL, hold=False)


@pytest.mark.parametrize("hold", [True, False])
def test_the_hold_holds_the_command_over_the_period_or_not(hold):
    """Half a period after the start the controller's command has moved
    (its pose input moves every plant step); the held drive still asks
    for the command of the tick, the straight one for the present."""
    builder, robot = _box_robot(hold=hold)
    assert robot.drive.hold is hold
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()

    def asked_and_now():
        drive = robot.drive.GetMyContextFromRoot(context)
        desired = robot.drive.get_desired_state_output_port().Eval(drive)
        command = robot.controller.get_wheel_velocities_output_port().Eval(
            robot.controller.GetMyContextFromRoot(context))
        wheels = desired[len(desired) // 2:]
        return wheels * 0.06, command  # rad/s times r, signs +1

    simulator.AdvanceTo(0.001)
    tick = asked_and_now()[1].copy()
    simulator.AdvanceTo(0.05)
    asked, now = asked_and_now()
    assert np.abs(now - tick).max() > 1e-3  # the command moved
    np.testing.assert_allclose(asked, now if not hold else tick,
                               atol=1e-12)
