"""The Python entry points under wrong arguments: each raises TypeError
(a wrong type) or ValueError (a wrong value) whose message names the
argument and says what it must be; none lets a SystemExit (Drake's failed
internal check) escape. One row per case."""

import math

import pytest
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

import drake_adaptive as da
from drake_adaptive.loop.judge import JudgeCriteria
from drake_adaptive.loop.simulate import StuckRule
from drake_adaptive.worlds.errors import ScenarioValidationError
from drake_adaptive.systems.noise import (
    NoiseParams, NoisyRanges, OdometryDrift)

from api_calls import (
    GOAL, START, a_logged_diagram, bare_plant, multibody_robot, robot,
    shipped_robot_plant)


def second_robot_on_one_model_instance():
    builder, plant, scene_graph = shipped_robot_plant()
    for name in ("a", "b"):
        da.add_adaptive_robot(builder, name=name, start=START, goal=GOAL,
                              plant=plant, scene_graph=scene_graph)


def simulate_robots(**kwargs):
    diagram, r = a_logged_diagram()
    arguments = dict(diagram=diagram, robots=[r], t_max=1.0)
    arguments.update(kwargs)
    return da.simulate_robots(**arguments)


def scenario():
    return da.Scenario(name="free", goal=GOAL, starts=[START], t_max=5.0)


def hand_made_robot_without_planner_params():
    """A robot assembled by hand (no ``planner_params``): simulate_robots
    falls back to its planner's period, as its logs do."""
    diagram, r = a_logged_diagram()
    r.planner_params = None
    (result,) = da.simulate_robots(diagram, [r], t_max=0.5)
    return result


def a_context_call(method, *args, **kwargs):
    """``robot.<method>(...)`` on a built kinematic robot."""
    diagram, r = a_logged_diagram()
    return getattr(r, method)(*args, **kwargs)


def scenario_with(**groups):
    da.validate_scenario(da.Scenario(name="s", goal=GOAL, starts=[START],
                                     **groups))


# (id, call, exception, words the message must hold)
CASES = [
    # add_adaptive_robot
    ("start-text", lambda: robot(start="xyz"), TypeError, "start must be"),
    ("start-2-long", lambda: robot(start=[0.0, 0.0]), ValueError,
     "start must be [u, v, theta]"),
    ("start-nan", lambda: robot(start=[0.0, math.nan, 0.0]), ValueError,
     "start must be"),
    ("start-none", lambda: robot(start=None), TypeError, "start must be"),
    ("goal-text", lambda: robot(goal="far"), TypeError, "goal must be"),
    ("goal-3-long", lambda: robot(goal=[1.0, 2.0, 3.0]), ValueError,
     "goal must be [u_o, v_o]"),
    ("goal-inf", lambda: robot(goal=[math.inf, 0.0]), ValueError,
     "goal must be"),
    ("goal-number", lambda: robot(goal=3.0), TypeError, "goal must be"),
    ("log-text", lambda: robot(log="yes"), TypeError,
     "log must be True or False"),
    ("log-number", lambda: robot(log=1), TypeError, "log must be True"),
    ("name-number", lambda: robot(name=3), TypeError, "name must be a str"),
    ("kind-list", lambda: robot(kind=["paper"]), TypeError,
     "kind must be a planner name"),
    ("kind-unknown", lambda: robot(kind="fastest"), ValueError,
     "unknown planner 'fastest'"),
    ("color-text", lambda: robot(color="blue"), TypeError,
     "color must be [r, g, b, a]"),
    ("planner-text", lambda: robot(planner="fast"), TypeError,
     "planner must be a PlannerParams"),
    ("obstacles-one-circle",
     lambda: robot(obstacles=da.Circle(center=[1.0, 1.0], radius=0.1)),
     TypeError, "obstacles must be a sequence"),
    ("chassis-number", lambda: multibody_robot(chassis=5), TypeError,
     "chassis must be a body name"),
    ("wheel-joints-numbers", lambda: multibody_robot(wheel_joints=(1, 2)),
     TypeError, "wheel_joints must be two joint names"),
    ("wheel-joints-text", lambda: multibody_robot(wheel_joints="ab"),
     TypeError, "wheel_joints must be two joint names"),
    ("wheel-joints-three",
     lambda: multibody_robot(wheel_joints=("a", "b", "c")), TypeError,
     "wheel_joints must be two joint names"),
    ("wheel-radius-negative", lambda: multibody_robot(wheel_radius=-0.1),
     ValueError, "wheel_radius must be > 0"),
    ("model-instance-number", lambda: multibody_robot(model_instance=2),
     TypeError, "model_instance must be a ModelInstanceIndex"),
    ("chassis-without-plant", lambda: robot(chassis="chassis"), ValueError,
     "chassis is for a MultibodyPlant robot"),
    ("second-robot-same-model-instance", second_robot_on_one_model_instance,
     ValueError, "model_instance 'robot' is already driven"),
    # simulate_robots, simulate
    ("robots-none", lambda: simulate_robots(robots=None), TypeError,
     "robots must be a sequence of AdaptiveRobot"),
    ("robots-one-robot", lambda: simulate_robots(
        robots=a_logged_diagram()[1]), TypeError, "robots must be a"),
    ("stuck-text", lambda: simulate_robots(stuck="x"), TypeError,
     "stuck must be a StuckRule"),
    ("diagram-text", lambda: simulate_robots(diagram="d"), TypeError,
     "diagram must be a built pydrake Diagram"),
    ("criteria-text", lambda: simulate_robots(criteria="strict"), TypeError,
     "criteria must be a JudgeCriteria"),
    ("obstacles-text", lambda: simulate_robots(obstacles="walls"), TypeError,
     "simulate_robots: obstacles must be a sequence"),
    ("stuck-rule-text-window", lambda: StuckRule(window="x"), ValueError,
     "StuckRule.window must be a number >= 0"),
    ("stuck-rule-nan", lambda: StuckRule(progress=math.nan), ValueError,
     "StuckRule.progress must be a number >= 0"),
    ("criteria-for-text", lambda: JudgeCriteria.for_robot("r"), TypeError,
     "robot must be a RobotParams"),
    ("criteria-negative-body", lambda: JudgeCriteria(body_radius=-1.0),
     ValueError, "JudgeCriteria.body_radius must be positive"),
    ("check-period-zero", lambda: simulate_robots(check_period=0.0),
     ValueError, "check_period must be > 0"),
    ("t-max-text", lambda: simulate_robots(t_max="long"), ValueError,
     "t_max must be a number"),
    ("simulate-stuck-text", lambda: da.simulate(scenario(), stuck="x"),
     TypeError, "stuck must be a StuckRule"),
    ("simulate-criteria-number",
     lambda: da.simulate(scenario(), criteria=0.1), TypeError,
     "criteria must be a JudgeCriteria"),
    ("simulate-diagram-text", lambda: da.simulate(scenario(), diagram="d"),
     TypeError, "diagram must be a Diagram"),
    # make_planner
    ("make-planner-kind-list", lambda: da.make_planner(kind=["paper"]),
     TypeError, "kind must be a planner name"),
    ("make-planner-params-text",
     lambda: da.make_planner("extended", params="fast"), TypeError,
     "params must be a PlannerParams"),
    ("make-planner-sonar-dict",
     lambda: da.make_planner("paper", sonar={"max_range": 1.0}), TypeError,
     "sonar must be a SonarParams"),
    ("make-planner-robot-text", lambda: da.make_planner("bug2", robot="r"),
     TypeError, "robot must be a RobotParams"),
    # The systems' constructors
    ("sonar-ring-sonar-text", lambda: da.SonarRing(sonar="wide"), TypeError,
     "SonarRing: sonar must be a SonarParams"),
    ("sonar-ring-obstacles-number", lambda: da.SonarRing(obstacles=5),
     TypeError, "obstacles must be a sequence"),
    ("sonar-ring-obstacle-dict",
     lambda: da.SonarRing(obstacles=[{"center": [0, 0]}]), TypeError,
     "obstacles[0] must be a Circle, Box or Polygon"),
    ("plant-robot-dict", lambda: da.DifferentialDrivePlant(robot={}),
     TypeError, "DifferentialDrivePlant: robot must be a RobotParams"),
    ("plant-initial-pose-text",
     lambda: da.DifferentialDrivePlant(initial_pose="xyz"), ValueError,
     "initial_pose: expected a list"),
    ("plant-period-text", lambda: da.DifferentialDrivePlant(period="0.1"),
     ValueError, "period: must be a finite number"),
    ("controller-controller-number",
     lambda: da.PIController(controller=2.0), TypeError,
     "PIController: controller must be a ControllerParams"),
    ("controller-robot-planner",
     lambda: da.PIController(robot=da.PlannerParams()), TypeError,
     "PIController: robot must be a RobotParams"),
    ("planner-params-text", lambda: da.AdaptivePathPlanner(params="fast"),
     TypeError, "AdaptivePathPlanner: params must be a PlannerParams"),
    ("planner-sonar-robot",
     lambda: da.AdaptivePathPlanner(sonar=da.RobotParams()), TypeError,
     "AdaptivePathPlanner: sonar must be a SonarParams"),
    ("scenegraph-sonar-sonar-text",
     lambda: da.SceneGraphSonarRing(sonar="x"), TypeError,
     "SceneGraphSonarRing: sonar must be a SonarParams"),
    ("scenegraph-sonar-excluded-text",
     lambda: da.SceneGraphSonarRing(excluded_geometries="ab"), TypeError,
     "excluded_geometries must be an iterable of GeometryId"),
    ("scenegraph-sonar-excluded-numbers",
     lambda: da.SceneGraphSonarRing(excluded_geometries=[1, 2]), TypeError,
     "excluded_geometries[0] must be a GeometryId"),
    ("scenegraph-sonar-height-text",
     lambda: da.SceneGraphSonarRing(height="high"), ValueError,
     "height: must be a finite number"),
    ("noisy-ranges-noise-dict",
     lambda: NoisyRanges(noise={}, max_range=0.65), TypeError,
     "noise must be a NoiseParams"),
    ("odometry-noise-text", lambda: OdometryDrift(noise="low"), TypeError,
     "noise must be a NoiseParams"),
    ("planar-pose-offset-text",
     lambda: da.PlanarBodyPose(body_index=1, period=0.1, offset="ab"),
     TypeError, "offset must be [x, y]"),
    ("planar-pose-body-text",
     lambda: da.PlanarBodyPose(body_index="chassis", period=0.1),
     TypeError, "body_index must be a BodyIndex"),
    # The other entry points
    ("build-diagram-scenario-text", lambda: da.build_diagram("fig7"),
     TypeError, "scenario must be a Scenario"),
    ("build-diagram-log-text", lambda: da.build_diagram(scenario(), log="y"),
     TypeError, "log must be True or False"),
    ("simulate-scenario-none", lambda: da.simulate(None), TypeError,
     "scenario must be a Scenario"),
    ("simulate-meshcat-text", lambda: da.simulate(scenario(), meshcat="m"),
     TypeError, "meshcat must be a pydrake Meshcat"),
    ("load-scenario-number", lambda: da.load_scenario(5), TypeError,
     "path must be a file name"),
    ("add-scenario-world-text",
     lambda: da.add_scenario_world(DiagramBuilder(), "x"), TypeError,
     "scenario must be a Scenario"),
    ("add-obstacles-builder", lambda: da.add_obstacles(DiagramBuilder(), []),
     TypeError, "plant must be a pydrake MultibodyPlant"),
    ("add-floor-text", lambda: da.add_floor("plant"), TypeError,
     "plant must be a pydrake MultibodyPlant"),
    ("add-robot-model-text", lambda: da.add_robot_model("plant"), TypeError,
     "plant must be a pydrake MultibodyPlant"),
    ("write-sdf-obstacles-text", lambda: da.write_sdf("abc", "/tmp/x.sdf"),
     TypeError, "obstacles must be a sequence"),
    ("body-geometry-scene-graph-text",
     lambda: da.RobotBodyGeometry("sg", name="r"), TypeError,
     "scene_graph must be a pydrake SceneGraph"),
    ("linearize-pose-text",
     lambda: da.linearize_tracking_loop(pose="abc", reference=(0.1, 0.0)),
     TypeError, "pose must be 3 finite numbers"),
    ("linearize-mode-text", lambda: da.linearize_tracking_loop(
        pose=(0, 0, 0), reference=(0.1, 0.0), mode="fast"), TypeError,
     "mode must be a Mode"),
    ("rays-per-beam-fraction",
     lambda: da.SonarRing(sonar=da.SonarParams(rays_per_beam=2.5)),
     ValueError, "rays_per_beam: must be a whole number"),
    # The parameter groups and the obstacles
    ("sonar-angles-text",
     lambda: da.SonarParams(angles_deg="abc").validate(), ValueError,
     "angles_deg: expected a list of numbers"),
    ("sonar-angles-text-in-a-ring",
     lambda: da.SonarRing(sonar=da.SonarParams(angles_deg="abc")),
     ValueError, "angles_deg: expected a list of numbers"),
    ("robot-v-max-text", lambda: da.RobotParams(v_max="fast").validate(),
     ValueError, "robot.v_max: expected a number"),
    ("circle-center-text", lambda: da.Circle(center="ab"), TypeError,
     "Circle: center must be [u, v]"),
    ("circle-center-3-long", lambda: da.Circle(center=[1, 2, 3]),
     ValueError, "Circle: center must be [u, v]"),
    ("circle-radius-negative",
     lambda: da.Circle(center=[0, 0], radius=-1.0), ValueError,
     "Circle: radius must be a finite number >= 0"),
    ("circle-radius-nan",
     lambda: da.Circle(center=[0, 0], radius=math.nan), ValueError,
     "Circle: radius must be a finite number >= 0"),
    ("circle-radius-text", lambda: da.Circle(center=[0, 0], radius="big"),
     TypeError, "Circle: radius must be a number"),
    ("polygon-vertices-text", lambda: da.Polygon(vertices="abc"), TypeError,
     "Polygon: vertices must be a list of [u, v] points"),
    ("polygon-vertex-3-long",
     lambda: da.Polygon(vertices=[[0, 0], [1, 0, 0], [0, 1]]), ValueError,
     "Polygon: vertices[1] must be [u, v]"),
    ("box-size-1-long", lambda: da.Box(center=[0, 0], size=[1.0]),
     ValueError, "Box: size must be [length, width]"),
    ("box-size-negative", lambda: da.Box(center=[0, 0], size=[1.0, -1.0]),
     ValueError, "Box: size[1] must be a finite number >= 0"),
    ("box-angle-nan",
     lambda: da.Box(center=[0, 0], size=[1, 1], angle=math.nan),
     ValueError, "Box: angle must be a finite number"),
    # Parameter groups built in code: a switch, a number and a list field
    # given the wrong kind of value.
    ("planner-switch-number",
     lambda: da.make_planner("extended", params=da.PlannerParams(
         echo_map=1)), ValueError,
     "planner.echo_map: expected True or False, got int 1"),
    ("planner-switch-text",
     lambda: da.make_planner("extended", params=da.PlannerParams(
         speed_rule="no")), ValueError,
     "planner.speed_rule: expected True or False"),
    ("planner-number-list",
     lambda: da.make_planner("paper", params=da.PlannerParams(
         d_n=[0.1, 0.2])), ValueError,
     "planner.d_n: expected a number, got list"),
    ("sonar-angles-number",
     lambda: da.SonarRing(sonar=da.SonarParams(angles_deg=-1.0)),
     ValueError, "sonar.angles_deg: expected a list of numbers"),
    ("noise-sigma-negative",
     lambda: robot(noise=NoiseParams(range_sigma=-0.1)), ValueError,
     "noise.range_sigma: must be >= 0"),
    ("noise-seed-text", lambda: robot(noise=NoiseParams(seed="x")),
     ValueError, "noise.seed: expected a number"),
    ("noise-sigma-nan", lambda: robot(noise=NoiseParams(range_sigma=math.nan)),
     ValueError, "noise.range_sigma: must be a finite number"),
    ("scenario-robot-dict", lambda: scenario_with(robot={}),
     ScenarioValidationError,
     "robot: expected a RobotParams, got dict"),
    ("scenario-planner-dict", lambda: scenario_with(planner={}),
     ScenarioValidationError,
     "planner: expected a PlannerParams, got dict"),
    # The robot's context setters.
    ("set-start-context-none",
     lambda: a_context_call("set_start", None, START), TypeError,
     "set_start: context must be the root Context"),
    ("set-goal-context-none",
     lambda: a_context_call("set_goal", None, GOAL), TypeError,
     "set_goal: context must be the root Context"),
    ("set-params-context-none",
     lambda: a_context_call("set_params", None), TypeError,
     "set_params: context must be the root Context"),
    ("tunables-context-text", lambda: a_context_call("tunables", "ctx"),
     TypeError, "tunables: context must be the root Context"),
    ("set-start-other-diagram",
     lambda: a_context_call("set_start",
                            a_logged_diagram()[0].CreateDefaultContext(),
                            START),
     ValueError, "set_start: context must be the root context of the "
     "diagram that holds robot 'r'"),
    ("set-start-pose-text", lambda: a_context_call(
        "set_start", a_logged_diagram()[0].CreateDefaultContext(), "xyz"),
     TypeError, "set_start: pose must be [u, v, theta]"),
    ("default-pose-text", lambda: robot(default_pose="yes"), TypeError,
     "default_pose must be True or False"),
    # The world builders.
    ("scenario-world-height-text",
     lambda: da.add_scenario_world(DiagramBuilder(), scenario(),
                                   height="tall"), TypeError,
     "add_scenario_world: height must be a number of metres"),
    ("scenario-world-height-zero",
     lambda: da.add_scenario_world(DiagramBuilder(), scenario(), height=0.0),
     ValueError, "add_scenario_world: height must be > 0"),
    ("scenario-world-finalize-text",
     lambda: da.add_scenario_world(DiagramBuilder(), scenario(),
                                   finalize="no"), TypeError,
     "add_scenario_world: finalize must be True or False"),
    ("scenario-world-time-step-inf",
     lambda: da.add_scenario_world(DiagramBuilder(), scenario(),
                                   time_step=math.inf), ValueError,
     "add_scenario_world: time_step must be a finite number"),
    ("sdf-world-missing-file",
     lambda: da.add_sdf_world(DiagramBuilder(), "no-such-world.sdf"),
     ValueError, "add_sdf_world: path 'no-such-world.sdf': no such file"),
    ("sdf-world-path-number", lambda: da.add_sdf_world(DiagramBuilder(), 3),
     TypeError, "add_sdf_world: path must be a file path"),
    ("obstacles-prefix-number",
     lambda: da.add_obstacles(bare_plant()[0], [], prefix=3), TypeError,
     "add_obstacles: prefix must be a non-empty str"),
    ("obstacles-height-negative",
     lambda: da.add_obstacles(bare_plant()[0], [], height=-1.0), ValueError,
     "add_obstacles: height must be > 0"),
    ("floor-friction-nan",
     lambda: da.add_floor(bare_plant()[0], friction=math.nan), ValueError,
     "add_floor: friction must be a finite number"),
    ("floor-friction-zero",
     lambda: da.add_floor(bare_plant()[0], friction=0.0), ValueError,
     "add_floor: friction must be > 0"),
    ("floor-bounds-3-long",
     lambda: da.add_floor(bare_plant()[0], bounds=[0, 0, 1]), TypeError,
     "add_floor: bounds must be [u0, v0, u1, v1]"),
    ("robot-model-name-number",
     lambda: da.add_robot_model(bare_plant()[0], name=0), TypeError,
     "add_robot_model: name must be a str"),
    ("write-sdf-model-name-empty",
     lambda: da.write_sdf([], "w.sdf", model_name=""), ValueError,
     "write_sdf: model_name must be a non-empty str"),
    ("write-sdf-height-text",
     lambda: da.write_sdf([], "w.sdf", height="tall"), TypeError,
     "write_sdf: height must be a number of metres"),
    ("sdf-world-path-unknown", lambda: da.sdf_world_path("moon"), ValueError,
     "name: unknown SDF world 'moon'"),
    ("make-planner-kind-unknown", lambda: da.make_planner("fastest"),
     ValueError, "kind: unknown planner 'fastest'"),
    # The rest.
    ("body-geometry-color-text",
     lambda: da.RobotBodyGeometry(bare_plant()[1], name="b", color="red"),
     TypeError, "RobotBodyGeometry: color must be [r, g, b, a]"),
    ("body-geometry-name-empty",
     lambda: da.RobotBodyGeometry(bare_plant()[1], name=""), ValueError,
     "RobotBodyGeometry: name must be a non-empty str"),
    ("linearize-mode-list",
     lambda: da.linearize_tracking_loop(pose=START, reference=GOAL,
                                        mode=[0]), TypeError,
     "linearize_tracking_loop: mode must be a Mode"),
    ("linearize-controller-text",
     lambda: da.linearize_tracking_loop(pose=START, reference=GOAL,
                                        controller="fast"), TypeError,
     "linearize_tracking_loop: controller must be a ControllerParams"),
    ("stuck-loop-distance-zero", lambda: StuckRule(loop_distance=0.0),
     ValueError, "StuckRule.loop_distance must be a finite number > 0"),
    ("stuck-loop-heading-zero", lambda: StuckRule(loop_heading_deg=0.0),
     ValueError, "StuckRule.loop_heading_deg must be a finite number > 0"),
    ("judge-tolerance-bool", lambda: JudgeCriteria(goal_tolerance=True),
     ValueError, "JudgeCriteria.goal_tolerance must be positive"),
    ("simulate-t-max-bool", lambda: da.simulate(scenario(), t_max=True),
     ValueError, "t_max must be a number"),
]


@pytest.mark.parametrize("call, error, words", [c[1:] for c in CASES],
                         ids=[c[0] for c in CASES])
def test_a_wrong_argument_is_named(call, error, words):
    try:
        call()
    except SystemExit as e:  # pragma: no cover - the failure shown
        pytest.fail(f"SystemExit escaped: {e}")
    except (TypeError, ValueError) as e:
        assert type(e) is error, (type(e).__name__, str(e))
        assert words in str(e), str(e)
        assert "\n" not in str(e).strip(), str(e)
    else:
        pytest.fail("no error raised")


@pytest.mark.parametrize("taken", ["r"] + [f"r_{log}" for log in (
    "pose_log", "mode_log", "ranges_log", "wheel_log", "goal_log")])
def test_a_name_taken_in_the_builder_is_refused_before_build(taken):
    """Drake's Build would end the interpreter (SystemExit) on two
    systems of one name; the robot refuses first, naming it. A robot takes
    two kinds of names in the builder: its box (its systems are named
    inside it) and its loggers."""
    from pydrake.systems.primitives import ConstantVectorSource
    builder = DiagramBuilder()
    builder.AddNamedSystem(taken, ConstantVectorSource([0.0]))
    with pytest.raises(ValueError, match=f"already has a system named "
                       f"'{taken}'"):
        da.add_adaptive_robot(builder, name="r", start=START, goal=GOAL,
                              log=True)


@pytest.mark.parametrize("part", ["planner", "sonar", "controller", "goal",
                                  "plant"])
def test_a_system_named_as_a_robot_part_beside_it_builds(part):
    """The robot's parts are named inside its box: a caller's ``r_sonar``
    beside robot ``r`` (before the box, a clash Drake ended the
    interpreter on) builds, and the robot's part is its own."""
    from pydrake.systems.primitives import ConstantVectorSource
    builder = DiagramBuilder()
    mine = builder.AddNamedSystem(f"r_{part}", ConstantVectorSource([0.0]))
    r = da.add_adaptive_robot(builder, name="r", start=START, goal=GOAL,
                              log=True)
    diagram = builder.Build()
    assert diagram.GetSubsystemByName(f"r_{part}") is mine
    assert r.diagram.GetSubsystemByName(part) is not mine


def test_two_robots_on_one_plant_each_in_its_model_instance_work():
    """The working way for two MultibodyPlant robots in one plant: one
    model instance each."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder,
                                                     time_step=0.001)
    da.add_floor(plant)
    instances = [da.add_robot_model(plant, name=n) for n in ("a", "b")]
    plant.Finalize()
    robots = [da.add_adaptive_robot(
        builder, name=n, start=[0.0, y, 0.0], goal=[1.0, y], plant=plant,
        scene_graph=scene_graph, model_instance=i, log=True)
        for n, y, i in (("a", 0.0, instances[0]), ("b", 2.0, instances[1]))]
    results = da.simulate_robots(builder.Build(), robots, t_max=1.0)
    assert [r.robot for r in results] == ["a", "b"]
    for r, y in zip(results, (0.0, 2.0)):
        assert r.end_pose[0] > 0.02 and abs(r.end_pose[1] - y) < 0.05


def test_a_hand_made_robot_without_planner_params_is_simulated():
    result = hand_made_robot_without_planner_params()
    assert result.ticks == 5


def test_numpy_start_and_goal_are_numbers_too():
    import numpy as np
    r = robot(start=np.zeros(3), goal=np.array([2.0, 0.0]))
    context = r.plant.CreateDefaultContext()
    assert list(r.plant.get_pose_output_port().Eval(context)) == [0.0] * 3


def test_a_numpy_bool_is_a_switch_too():
    import numpy
    planner = da.make_planner("extended", params=da.PlannerParams(
        echo_map=numpy.True_, speed_rule=numpy.bool_(True)))
    assert planner.params.echo_map


def test_the_defaults_still_construct():
    """The checks refuse no default: every obstacle, parameter group and
    system built with no arguments."""
    for kind in (da.Circle, da.Box, da.Polygon, da.SonarParams,
                 da.RobotParams, da.PlannerParams, da.ControllerParams):
        kind()
    da.SonarRing()
    da.DifferentialDrivePlant()
    da.PIController()
    da.AdaptivePathPlanner()
    da.SceneGraphSonarRing()
    for kind in da.planner_names():
        da.make_planner(kind)
    OdometryDrift(noise=NoiseParams())
    assert isinstance(StuckRule(), StuckRule)


@pytest.mark.parametrize("kind", da.planner_names())
def test_every_planners_memory_has_the_shared_fields(kind):
    """mode and goal, the same in every planner's memory: the mode of the
    latest period (the planner's output) and the goal it was built for."""
    planner = da.make_planner(kind)
    context = planner.CreateDefaultContext()
    memory = planner.memory(context)
    assert memory.mode == da.Mode.MOTION_TRACKING and memory.goal is None
    planner.get_pose_input_port().FixValue(context, [0.0, 0.0, 0.0])
    planner.get_ranges_input_port().FixValue(context, [0.65] * 8)
    planner.get_goal_input_port().FixValue(context, [2.0, 1.0])
    for goal in ([2.0, 1.0], [0.01, 0.0]):  # the second one is reached
        planner.get_goal_input_port().FixValue(context, goal)
        planner.ExecuteForcedEvents(context)
        memory = planner.memory(context)
        assert isinstance(memory.mode, da.Mode)
        assert memory.mode == da.Mode(int(
            planner.get_mode_output_port().Eval(context)[0]))
        assert memory.goal == tuple(goal)
    assert memory.mode == da.Mode.GOAL_REACHED
