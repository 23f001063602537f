"""The closed loop of the paper for one start of a scenario, as one Drake
diagram: :func:`add_adaptive_robot` with the scenario's parameters, noise
and loggers, and the robot's signals exported. The robot is the kinematic
plant of eq. (2), or the shipped SDFormat robot in a MultibodyPlant."""

import operator

from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

from drake_adaptive.loop.robots import add_adaptive_robot, connect_loop
from drake_adaptive.worlds.multibody import (
    add_floor, add_robot_model, add_scenario_world)
from drake_adaptive.worlds.scenario import Scenario

__all__ = ["ROBOTS", "build_diagram", "check_start_index", "connect_loop",
           "robot_system"]

ROBOTS = ("kinematic", "multibody")
"""The robots :func:`build_diagram` can drive: ``kinematic``, eq. (2)
integrated exactly (:class:`DifferentialDrivePlant`); ``multibody``, the
shipped SDFormat robot (``robot_model_path()``) rolling on its wheels in a
MultibodyPlant with contact."""

MULTIBODY_TIME_STEP = 1e-3
"""The MultibodyPlant's step (s) for ``robot="multibody"``: contact of
rigid wheels on the floor, 100 steps per planner period."""


HALFSPACE_FLOOR_MAX = 50
"""Most obstacles of a world whose multibody floor is a ``HalfSpace``;
a world of more (BARN's: some 200 cylinders) stands on a box floor
(``worlds/multibody.add_floor``: Drake crashes on a half space beside
some hundred anchored geometries). The paper worlds, of at most a dozen,
keep the half space and their runs."""

FLOOR_MARGIN = 20.0
"""How far (m) a box floor reaches past the obstacles' bounds: the robot
may drive round the outside of a BARN field."""


def _multibody_world(builder, scenario: Scenario):
    """The scenario's obstacles, the floor and the shipped robot in one
    discrete MultibodyPlant (named ``plant``, finalized)."""
    plant, scene_graph = AddMultibodyPlantSceneGraph(
        builder, time_step=MULTIBODY_TIME_STEP)
    add_scenario_world(builder, scenario, plant=plant,
                       scene_graph=scene_graph)
    bounds = None
    if len(scenario.obstacles) > HALFSPACE_FLOOR_MAX:
        from drake_adaptive.geometry.obstacles import ObstacleField
        u0, v0, u1, v1 = ObstacleField(scenario.obstacles).bounds()
        m = FLOOR_MARGIN
        bounds = (u0 - m, v0 - m, u1 + m, v1 + m)
    add_floor(plant, bounds=bounds)
    add_robot_model(plant, name="robot")
    plant.Finalize()
    return plant, scene_graph


def robot_system(diagram, name: str):
    """The subsystem ``name`` (``plant``, ``sonar``, ``planner``,
    ``controller``, ``goal``, ...) of the robot of a :func:`build_diagram`
    diagram: inside its sub-Diagram ``robot``."""
    return diagram.GetSubsystemByName("robot").GetSubsystemByName(name)


def check_start_index(scenario: Scenario, start_index) -> int:
    """``start_index`` as an int, or ValueError naming it."""
    count = len(scenario.starts)
    if isinstance(start_index, bool):
        raise ValueError(f"start_index must be an integer, got {start_index!r}")
    try:
        start_index = operator.index(start_index)
    except TypeError:
        raise ValueError(f"start_index must be an integer, got "
                         f"{start_index!r}") from None
    if not 0 <= start_index < count:
        raise ValueError(
            f"start_index {start_index} is out of range: scenario "
            f"{scenario.name!r} has {count} start(s)"
            + (f", 0...{count - 1}" if count else ""))
    return int(start_index)


def check_scenario_input(scenario: Scenario) -> None:
    """A scenario built or changed in Python gets the checks a YAML file
    gets (``ScenarioValidationError``, a ValueError, naming the field)."""
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario must be a Scenario (load_scenario's), "
                        f"got {type(scenario).__name__}")
    from drake_adaptive.worlds.validation import validate_scenario
    validate_scenario(scenario, scenario.name or "<python>")


def build_diagram(scenario: Scenario, start_index: int = 0, *,
                  log: bool = True, robot: str = "kinematic",
                  meshcat=None):
    """The closed loop of the paper for one start of ``scenario``.

    ``robot`` is one of :data:`ROBOTS`. With ``"multibody"`` the
    subsystem ``plant`` is a MultibodyPlant (with ``scene_graph``) holding
    the obstacles, the floor and the shipped robot, and the robot's pose
    and wheels go through ``planar_pose`` and ``drive``; the sonar stays
    the analytic :class:`SonarRing` over the scenario's obstacles, so that
    only the physics differs from the kinematic robot. With ``meshcat`` (a
    ``pydrake.geometry.Meshcat``) a MeshcatVisualizer shows the run live;
    the kinematic robot is then registered with a SceneGraph world too
    (its sonar still the analytic one).

    The robot is one sub-Diagram named ``robot`` (see
    :func:`add_adaptive_robot`) holding ``plant`` (the kinematic robot),
    ``sonar``, ``planner``, ``controller`` and ``goal`` (a
    :class:`RobotGoal` feeding the planner's ``goal`` port); find them
    with :func:`robot_system`. With ``log`` the diagram also holds
    ``pose_log``, ``mode_log``, ``ranges_log``, ``wheel_log`` and
    ``goal_log`` (VectorLogSinks sampled every planner period). The diagram exports the ``pose``, ``mode``, ``ranges``, ``reference`` and
    ``wheel_velocities`` signals as output ports of the same names.

    When ``scenario.noise`` turns it on, the robot's ``odometry`` (an
    :class:`OdometryDrift`) stands between the plant's pose and the planner
    and controller, and ``range_noise`` (a :class:`NoisyRanges`) between
    the sonar and the planner. ``pose`` and ``ranges`` (exported and
    logged) stay the true ones: the judge works on the true pose.

    The scenario is checked first as a scenario file would be
    (``validate_scenario``), and ``start_index`` must name one of its
    starts: both raise a ValueError naming the field.
    """
    check_scenario_input(scenario)
    return assemble_diagram(scenario, check_start_index(scenario,
                                                        start_index),
                            log=log, robot=robot, meshcat=meshcat)


def assemble_diagram(scenario: Scenario, start_index: int, *,
                     log: bool = True, robot: str = "kinematic",
                     meshcat=None):
    """:func:`build_diagram` for a scenario its caller has just checked
    (``check_scenario_input``) and a checked ``start_index``:
    :func:`~drake_adaptive.loop.simulate.simulate` checks both first, and
    checking a BARN world again was a measurable part of a run."""
    if robot not in ROBOTS:
        raise ValueError(f"robot must be one of {', '.join(ROBOTS)}, got "
                         f"{robot!r}")
    builder = DiagramBuilder()
    plant = scene_graph = None
    if robot == "multibody":
        plant, scene_graph = _multibody_world(builder, scenario)
    elif meshcat is not None:
        # Only to be seen: "plant" is the kinematic robot's name here.
        world, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
        world.set_name("world")
        add_scenario_world(builder, scenario, plant=world,
                           scene_graph=scene_graph, finalize=True)
    # The shipped model's r and b are the scenario's defaults;
    # add_adaptive_robot refuses a scenario whose robot differs from it.
    robot = add_adaptive_robot(
        builder, name="", start=scenario.starts[start_index],
        goal=scenario.goal, obstacles=scenario.obstacles,
        robot=scenario.robot, sonar=scenario.sonar,
        planner=scenario.planner, controller=scenario.controller,
        noise=scenario.noise, log=log, kind=scenario.planner_kind,
        plant=plant, scene_graph=scene_graph,
        # The plant is this diagram's own: its default pose is the start,
        # so that any Simulator of the diagram starts there.
        default_pose=plant is not None)
    if meshcat is not None:
        from pydrake.geometry import MeshcatVisualizer
        MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
    builder.ExportOutput(robot.pose, "pose")
    builder.ExportOutput(robot.mode, "mode")
    builder.ExportOutput(robot.ranges, "ranges")
    builder.ExportOutput(robot.reference, "reference")
    builder.ExportOutput(robot.wheel_velocities, "wheel_velocities")
    diagram = builder.Build()
    diagram.set_name(scenario.name or "adaptive_path_planning")
    return diagram

