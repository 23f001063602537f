"""Written the way a user would: their own DiagramBuilder, their own plant
or a MultibodyPlant world, only the package's public names."""

import importlib.util
import math
import pathlib
import subprocess
import sys

import numpy as np
import pytest
from pydrake.geometry import Meshcat
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

import drake_adaptive as da

ROOT = pathlib.Path(__file__).resolve().parent.parent


def run_until_reached(diagram, mode_port, system, t_max):
    simulator = Simulator(diagram)

    def monitor(root_context):
        if mode_port.Eval(system.GetMyContextFromRoot(root_context))[0] == (
                da.Mode.GOAL_REACHED):
            return EventStatus.ReachedTermination(diagram, "reached")
        return EventStatus.Succeeded()

    simulator.set_monitor(monitor)
    simulator.AdvanceTo(t_max)
    return simulator.get_context()


class UnicyclePlant(LeafSystem):
    """A user's own robot: a unicycle fed wheel speeds, Euler-integrated at
    its own 50 ms step (not the planner's 0.1 s), reporting its pose."""

    def __init__(self, *, start, half_axle):
        super().__init__()
        self._b = half_axle
        self._wheels = self.DeclareVectorInputPort("wheels", 2)
        self._state = self.DeclareDiscreteState(np.asarray(start, float))
        self.DeclareStateOutputPort("pose", self._state)
        self.DeclarePeriodicDiscreteUpdateEvent(0.05, 0.0, self._step)

    def _step(self, context, discrete_state):
        v_r, v_l = np.clip(self._wheels.Eval(context), -0.4, 0.4)
        u, v, theta = context.get_discrete_state(self._state).get_value()
        speed, omega = (v_r + v_l) / 2, (v_r - v_l) / (2 * self._b)
        discrete_state.set_value(self._state, [
            u + 0.05 * speed * math.cos(theta),
            v + 0.05 * speed * math.sin(theta), theta + 0.05 * omega])


def test_users_own_plant_driven_to_goal_by_the_planner():
    scenario = da.load_scenario(ROOT / "scenarios" / "fig7_four_squares.yaml")
    builder = DiagramBuilder()
    robot = da.RobotParams()
    plant = builder.AddSystem(UnicyclePlant(start=scenario.starts[1],
                                            half_axle=robot.half_axle))
    sonar = builder.AddSystem(da.SonarRing(obstacles=scenario.obstacles))
    planner = builder.AddSystem(da.AdaptivePathPlanner())
    controller = builder.AddSystem(da.PIController())
    goal = builder.AddSystem(ConstantVectorSource(scenario.goal))
    pose = plant.GetOutputPort("pose")
    for port in (sonar.get_pose_input_port(), planner.get_pose_input_port(),
                 controller.get_pose_input_port()):
        builder.Connect(pose, port)
    builder.Connect(sonar.get_ranges_output_port(),
                    planner.get_ranges_input_port())
    builder.Connect(goal.get_output_port(), planner.get_goal_input_port())
    builder.Connect(planner.get_reference_output_port(),
                    controller.get_reference_input_port())
    builder.Connect(planner.get_mode_output_port(),
                    controller.get_mode_input_port())
    builder.Connect(controller.get_wheel_velocities_output_port(),
                    plant.GetInputPort("wheels"))
    log = LogVectorOutput(pose, builder, publish_period=0.1)
    diagram = builder.Build()
    context = run_until_reached(diagram, planner.get_mode_output_port(),
                                planner, scenario.t_max)
    poses = log.FindLog(context).data().T
    assert math.dist(poses[-1, :2], scenario.goal) <= 0.05
    field_clearance = da.geometry.obstacles.ObstacleField(
        scenario.obstacles).signed_distances(poses[:, :2]) - robot.body_radius
    assert field_clearance.min() > 0.0


@pytest.mark.parametrize("name", ["fig8_u_shapes", "fig10_mixed_shapes"])
def test_multibody_world_with_scenegraph_sonar_reaches_goal(name):
    """A MultibodyPlant world from a scenario YAML, the robot added with
    the helper, sensing through SceneGraph."""
    scenario = da.load_scenario(ROOT / "scenarios" / f"{name}.yaml")
    builder = DiagramBuilder()
    _, scene_graph = da.add_scenario_world(builder, scenario)
    robot = da.add_adaptive_robot(
        builder, name="robot", start=scenario.starts[0], goal=scenario.goal,
        scene_graph=scene_graph, robot=scenario.robot, sonar=scenario.sonar,
        planner=scenario.planner, controller=scenario.controller)
    assert isinstance(robot.sonar, da.SceneGraphSonarRing)
    log = LogVectorOutput(robot.pose, builder, publish_period=0.1)
    diagram = builder.Build()
    context = run_until_reached(diagram, robot.mode, robot.diagram,
                                scenario.t_max)
    poses = log.FindLog(context).data().T
    assert math.dist(poses[-1, :2], scenario.goal) <= 0.05
    clearance = da.geometry.obstacles.ObstacleField(scenario.obstacles
                                          ).signed_distances(poses[:, :2])
    assert clearance.min() > scenario.robot.body_radius


def test_sdf_world_script_reaches_goal_in_meshcat(tmp_path):
    spec = importlib.util.spec_from_file_location(
        "sdf_world", ROOT / "diagrams" / "sdf_world.py")
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    meshcat = Meshcat()
    result = script.run(meshcat=meshcat, publish_period=1.0, t_max=600.0)
    assert result.outcome == "reached"
    assert math.dist(result.poses[-1, :2], script.DEFAULT_GOAL) <= 0.05
    assert result.min_clearance > 0.0
    html = meshcat.StaticHtml()
    assert len(html) > 100_000  # the scene and its animation are inlined
    assert meshcat.HasPath("/drake/visualizer/robot_body")


def test_sdf_world_is_the_scenario_world():
    """The shipped SDFormat file and the scenario it came from read the
    same ranges."""
    scenario = da.load_scenario(ROOT / "scenarios" / "fig10_mixed_shapes.yaml")
    queries = []
    keep = []
    for add in (lambda b: da.add_sdf_world(
            b, da.sdf_world_path("fig10_mixed_shapes")),
            lambda b: da.add_scenario_world(b, scenario)):
        builder = DiagramBuilder()
        _, scene_graph = add(builder)
        diagram = builder.Build()
        context = diagram.CreateDefaultContext()
        keep.append((diagram, context))
        queries.append(scene_graph.get_query_output_port().Eval(
            scene_graph.GetMyContextFromRoot(context)))
    ring = da.SceneGraphSonarRing()
    rng = np.random.default_rng(5)
    echoes = 0
    for pose in np.column_stack([rng.uniform(0, 6, 300), rng.uniform(0, 6, 300),
                                 rng.uniform(-math.pi, math.pi, 300)]):
        a, b = (ring.measure(q, pose) for q in queries)
        np.testing.assert_allclose(a, b, atol=1e-9)
        echoes += (a < 0.65).sum()
    assert echoes > 100


def embedding_examples() -> list[str]:
    """Every ```python block of docs/embedding.md, as printed."""
    text = (ROOT / "docs" / "embedding.md").read_text()
    return [b.split("```", 1)[0] for b in text.split("```python\n")[1:]]


@pytest.mark.parametrize("index", range(len(embedding_examples())))
def test_every_documented_example_runs_standalone_outside_the_clone(
        index, tmp_path):
    """Each block alone, in a fresh interpreter, in a folder that is not
    the clone: what a user copying it after ``pip install`` gets (the
    package is found as installed, its data files from the package)."""
    code = embedding_examples()[index]
    done = subprocess.run([sys.executable, "-c", code], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, (
        f"docs/embedding.md example {index + 1}:\n{code}\n{done.stderr}")


def test_the_documented_example_runs_to_the_goal(monkeypatch, tmp_path):
    """docs/embedding.md's first example, as printed."""
    code = next(b for b in embedding_examples()
                if b.startswith("import drake_adaptive"))
    monkeypatch.chdir(tmp_path)
    namespace = {}
    exec(compile(code, "embedding.md", "exec"), namespace)
    planner, diagram = namespace["planner"], namespace["diagram"]
    context = run_until_reached(diagram, planner.get_mode_output_port(),
                                planner, 200.0)
    assert planner.get_mode_output_port().Eval(
        planner.GetMyContextFromRoot(context))[0] == da.Mode.GOAL_REACHED


def test_a_robot_assembled_from_your_own_systems_gets_its_logs_and_a_judge():
    """An AdaptiveRobot filled in by hand (the systems wired as the first
    documented example wires them): ``add_logs`` adds what
    ``simulate_robots`` reads."""
    scenario = da.paper_scenarios()[0]
    builder = DiagramBuilder()
    plant = builder.AddSystem(da.DifferentialDrivePlant(
        initial_pose=scenario.starts[1]))
    sonar = builder.AddSystem(da.SonarRing(obstacles=scenario.obstacles))
    planner = builder.AddSystem(da.AdaptivePathPlanner())
    controller = builder.AddSystem(da.PIController())
    goal = builder.AddSystem(ConstantVectorSource(scenario.goal))
    da.loop.robots.connect_loop(builder, plant=plant, sonar=sonar,
                                planner=planner, controller=controller)
    builder.Connect(goal.get_output_port(), planner.get_goal_input_port())
    robot = da.AdaptiveRobot(
        name="mine", plant=plant, sonar=sonar, planner=planner,
        controller=controller, body=None, pose=plant.get_pose_output_port(),
        mode=planner.get_mode_output_port(),
        reference=planner.get_reference_output_port(),
        ranges=sonar.get_ranges_output_port(),
        wheel_velocities=plant.get_applied_wheel_velocities_output_port(),
        goal=None, robot_params=da.RobotParams(),
        planner_params=da.PlannerParams(),
        obstacles=tuple(scenario.obstacles),
        goal_signal=goal.get_output_port())
    logs = robot.add_logs(builder)
    assert sorted(logs) == sorted(["pose_log", "mode_log", "ranges_log",
                                   "wheel_log", "goal_log"])
    (result,) = da.simulate_robots(builder.Build(), [robot],
                                   t_max=scenario.t_max)
    assert result.outcome == "reached", result.reason
    assert result.min_clearance > 0.0


def test_a_multibody_run_is_shown_live_in_meshcat():
    meshcat = Meshcat()
    result = da.simulate(da.paper_scenarios()[0], 1, t_max=1.0,
                         robot="multibody", meshcat=meshcat)
    assert result.outcome == "timeout"
    assert meshcat.HasPath("/drake/visualizer/robot/chassis")
