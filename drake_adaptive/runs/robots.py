"""Adds one complete robot (plant, sonar, planner, controller) to a caller's
DiagramBuilder, so that any number of them can share one diagram."""

import dataclasses
import typing

from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_adaptive.systems.controller import PIController
from drake_adaptive.runs.diagram import connect_loop
from drake_adaptive.worlds.geometry import Obstacle
from drake_adaptive.params import (
    ControllerParams, PlannerParams, RobotParams, SonarParams, at_rate)
from drake_adaptive.planners import make_planner
from drake_adaptive.planners.paper import AdaptivePathPlanner
from drake_adaptive.systems.plant import DifferentialDrivePlant
from drake_adaptive.systems.robot_geometry import RobotBodyGeometry
from drake_adaptive.systems.scenegraph_sonar import SceneGraphSonarRing
from drake_adaptive.systems.sonar import SonarRing


@dataclasses.dataclass
class AdaptiveRobot:
    """The systems and ports of one robot added by
    :func:`add_adaptive_robot`. Output ports belong to the subsystems, so
    the caller connects or logs them in the same builder."""

    name: str
    plant: DifferentialDrivePlant
    sonar: typing.Union[SonarRing, SceneGraphSonarRing]
    planner: AdaptivePathPlanner
    controller: PIController
    body: typing.Optional[RobotBodyGeometry]
    """The body registered with SceneGraph; None with the analytic sonar."""

    pose: object
    """OutputPort: [u, v, θ] (m, m, rad) of the plant."""
    mode: object
    """OutputPort: the planner's :class:`Mode` as a number."""
    reference: object
    """OutputPort: the planner's [u_d, v_d] (m)."""
    ranges: object
    """OutputPort: the eight sonar ranges (m)."""
    wheel_velocities: object
    """OutputPort: the applied [v_r, v_l] (m/s)."""
    goal: typing.Optional[object]
    """InputPort: the planner's ``goal`` [u_o, v_o] (m), for the caller to
    connect; None when a fixed ``goal`` was given (then it is fed by a
    ConstantVectorSource named ``<name>_goal``)."""


def add_adaptive_robot(
        builder: DiagramBuilder, *, name: str, start, goal=None,
        scene_graph=None, obstacles: typing.Sequence[Obstacle] = (),
        robot: RobotParams = None, sonar: SonarParams = None,
        planner: PlannerParams = None, controller: ControllerParams = None,
        color=(0.2, 0.4, 0.8, 1.0), kind: str = "paper") -> AdaptiveRobot:
    """Adds a robot that starts at ``start`` [u, v, θ] and plans towards
    ``goal`` [u_o, v_o] (or towards whatever the caller connects to the
    returned ``goal`` input, when ``goal`` is None).

    Its subsystems are named ``<name>_plant``, ``<name>_sonar``,
    ``<name>_planner`` and ``<name>_controller`` (and ``<name>_body``,
    ``<name>_goal``), wired as in :func:`build_diagram`: the plant's pose
    feeds the sonar, planner and controller; the sonar's ranges feed the
    planner; the planner's reference and mode feed the controller, whose
    wheel speeds drive the plant. All run at ``planner.dt``: a ``sonar``
    or ``controller`` not given gets that period, and given ones must have
    it (``ValueError`` naming the field otherwise).

    With ``scene_graph`` the robot's body is registered there (as the
    source ``name``, so names must be unique) and the sonar is a
    :class:`SceneGraphSonarRing` that senses every proximity geometry
    except this body — the world and every other robot. Without it the
    sonar is a :class:`SonarRing` over ``obstacles``, which sees no other
    robot.
    """
    robot = robot or RobotParams()
    planner = planner or PlannerParams()
    # One rate: sonar and controller left to their defaults run at
    # planner.dt; given ones must already (connect_loop checks).
    sonar, controller = at_rate(planner.dt, sonar=sonar,
                                controller=controller)
    plant = builder.AddNamedSystem(f"{name}_plant", DifferentialDrivePlant(
        robot=robot, period=planner.dt, initial_pose=start))
    body = None
    if scene_graph is None:
        ring = builder.AddNamedSystem(f"{name}_sonar", SonarRing(
            obstacles=obstacles, sonar=sonar))
    else:
        body = builder.AddNamedSystem(f"{name}_body", RobotBodyGeometry(
            scene_graph, name=name, robot=robot, color=color))
        builder.Connect(plant.get_pose_output_port(),
                        body.get_pose_input_port())
        builder.Connect(body.get_geometry_pose_output_port(),
                        scene_graph.get_source_pose_port(body.source_id()))
        ring = builder.AddNamedSystem(f"{name}_sonar", SceneGraphSonarRing(
            sonar=sonar, excluded_geometries=body.body_geometry_ids()))
        builder.Connect(scene_graph.get_query_output_port(),
                        ring.get_query_object_input_port())
    brain = builder.AddNamedSystem(f"{name}_planner", make_planner(
        kind, params=planner, sonar=sonar))
    pi = builder.AddNamedSystem(f"{name}_controller", PIController(
        controller=controller, robot=robot, planner=planner))

    connect_loop(builder, plant=plant, sonar=ring, planner=brain,
                 controller=pi)
    pose = plant.get_pose_output_port()
    goal_input = brain.get_goal_input_port()
    if goal is not None:
        source = builder.AddNamedSystem(
            f"{name}_goal", ConstantVectorSource(list(goal)))
        builder.Connect(source.get_output_port(), goal_input)
        goal_input = None
    return AdaptiveRobot(
        name=name, plant=plant, sonar=ring, planner=brain, controller=pi,
        body=body, pose=pose, mode=brain.get_mode_output_port(),
        reference=brain.get_reference_output_port(),
        ranges=ring.get_ranges_output_port(),
        wheel_velocities=plant.get_applied_wheel_velocities_output_port(),
        goal=goal_input)
