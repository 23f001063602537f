"""Tunables, start and goal in the Context: a run set up on one built
diagram is the run of a diagram built with those values, bit for bit; a
goal is required and finite."""

import dataclasses
import math

import numpy as np
import pytest
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

import drake_adaptive as da

SCENARIO = da.paper_scenarios()[0]
GOAL = [3.0, 5.0]


def _build(kind, start, goal, *, multibody=False, name="r",
           obstacles=SCENARIO.obstacles, **params):
    builder = DiagramBuilder()
    plant = scene_graph = None
    if multibody:
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder,
                                                         time_step=1e-3)
        da.add_scenario_world(builder, SCENARIO, plant=plant,
                              scene_graph=scene_graph)
        da.add_floor(plant)
        da.add_robot_model(plant, name="robot")
        plant.Finalize()
    robot = da.add_adaptive_robot(
        builder, name=name, start=start, goal=goal, kind=kind, log=True,
        obstacles=obstacles, plant=plant, scene_graph=scene_graph, **params)
    return builder.Build(), robot


def _same_run(a, b):
    assert (a.outcome, a.reason, a.sim_time, a.ticks) == (
        b.outcome, b.reason, b.sim_time, b.ticks)
    np.testing.assert_array_equal(a.times, b.times)
    np.testing.assert_array_equal(a.poses, b.poses)
    np.testing.assert_array_equal(a.wheel_velocities, b.wheel_velocities)
    np.testing.assert_array_equal(a.modes, b.modes)
    assert a.min_clearance == b.min_clearance


# extended: a robot given without a_max gets one, and the controller's
# v_c comes from it (robot_for, controller_planner): set_params must
# derive both as a build does.
TUNINGS = {
    "paper": dict(planner=dataclasses.replace(SCENARIO.planner, d_s=0.3),
                  robot=dataclasses.replace(SCENARIO.robot, v_max=0.35)),
    "extended": dict(planner=dataclasses.replace(da.PlannerParams(),
                                                 d_s=0.3),
                     robot=da.RobotParams(v_max=0.35)),
}


@pytest.mark.parametrize("kind", ["paper", "extended"])
def test_a_run_set_in_the_context_is_the_run_of_a_fresh_build(kind):
    diagram, robot = _build(kind, SCENARIO.starts[0], SCENARIO.goal)
    context = diagram.CreateDefaultContext()
    robot.set_start(context, SCENARIO.starts[1])
    robot.set_goal(context, GOAL)
    robot.set_params(context, **TUNINGS[kind])
    t_max = 80.0
    (tuned,) = da.simulate_robots(diagram, [robot], t_max=t_max,
                                  obstacles=SCENARIO.obstacles,
                                  context=context)
    fresh_diagram, fresh_robot = _build(kind, SCENARIO.starts[1], GOAL,
                                        **TUNINGS[kind])
    (fresh,) = da.simulate_robots(fresh_diagram, [fresh_robot], t_max=t_max,
                                  obstacles=SCENARIO.obstacles)
    _same_run(tuned, fresh)
    # The run did change: not the build's own run.
    (built,) = da.simulate_robots(diagram, [robot], t_max=t_max,
                                  obstacles=SCENARIO.obstacles)
    assert built.start != tuned.start and built.goal != tuned.goal
    assert not np.array_equal(built.poses[:50], tuned.poses[:50])


@pytest.mark.parametrize("kind", ["paper", "extended"])
def test_a_multibody_run_set_in_the_context_is_a_fresh_builds(kind):
    diagram, robot = _build(kind, SCENARIO.starts[0], SCENARIO.goal,
                            multibody=True)
    context = diagram.CreateDefaultContext()
    # A heading more than π from the build's: the pose system's last θ
    # (its branch of the yaw) must be set too.
    start = [SCENARIO.starts[1][0], SCENARIO.starts[1][1], -2.8]
    robot.set_start(context, start)
    robot.set_goal(context, GOAL)
    tuning = dict(TUNINGS[kind], robot=da.RobotParams(v_max=0.35))
    if kind == "paper":
        tuning["planner"] = dataclasses.replace(da.PlannerParams(), d_s=0.3)
    robot.set_params(context, **tuning)
    (tuned,) = da.simulate_robots(diagram, [robot], t_max=4.0,
                                  context=context)
    fresh_diagram, fresh_robot = _build(kind, start, GOAL, multibody=True,
                                        **tuning)
    (fresh,) = da.simulate_robots(fresh_diagram, [fresh_robot], t_max=4.0)
    _same_run(tuned, fresh)
    np.testing.assert_allclose(tuned.poses[0], start, atol=1e-9)


def test_the_callers_context_is_left_as_set_for_another_run():
    diagram, robot = _build("paper", SCENARIO.starts[0], SCENARIO.goal)
    context = diagram.CreateDefaultContext()
    robot.set_start(context, SCENARIO.starts[2])
    first, second = (da.simulate_robots(diagram, [robot], t_max=5.0,
                                        obstacles=SCENARIO.obstacles,
                                        context=context)[0]
                     for _ in range(2))
    _same_run(first, second)
    assert first.start == SCENARIO.starts[2]


def test_the_judge_reads_the_body_from_the_context():
    diagram, robot = _build("paper", SCENARIO.starts[0], SCENARIO.goal)
    context = diagram.CreateDefaultContext()
    robot.set_params(context, robot=dataclasses.replace(
        SCENARIO.robot, body_radius=0.25))
    (result,) = da.simulate_robots(diagram, [robot], t_max=1.0,
                                   obstacles=SCENARIO.obstacles,
                                   context=context)
    assert result.criteria.body_radius == 0.25
    (result,) = da.simulate_robots(diagram, [robot], t_max=1.0,
                                   obstacles=SCENARIO.obstacles)
    assert result.criteria.body_radius == 0.2


def test_simulate_runs_a_context_of_the_diagram_it_is_given():
    scenario = dataclasses.replace(SCENARIO, starts=[SCENARIO.starts[0]])
    diagram = da.build_diagram(scenario, 0)
    context = diagram.CreateDefaultContext()
    plant = da.loop.diagram.robot_system(diagram, "plant")
    plant.set_pose(plant.GetMyMutableContextFromRoot(context),
                   SCENARIO.starts[1])
    tuned = da.simulate(scenario, 0, t_max=30.0, diagram=diagram,
                        context=context)
    moved = dataclasses.replace(SCENARIO, starts=[SCENARIO.starts[1]])
    _same_run(tuned, da.simulate(moved, 0, t_max=30.0))
    with pytest.raises(ValueError, match="context: give the diagram"):
        da.simulate(scenario, 0, t_max=1.0, context=context)
    other = da.build_diagram(scenario, 0).CreateDefaultContext()
    with pytest.raises(ValueError, match="not a context of this diagram"):
        da.simulate(scenario, 0, t_max=1.0, diagram=diagram, context=other)


def _message(call) -> str:
    with pytest.raises(ValueError) as raised:
        call()
    return str(raised.value)


def test_set_params_refuses_what_the_constructors_refuse_with_their_words():
    diagram, robot = _build("paper", SCENARIO.starts[0], SCENARIO.goal)
    context = diagram.CreateDefaultContext()
    bad = dataclasses.replace(da.PlannerParams(), d_s=0.9)  # beyond d_e
    assert _message(lambda: robot.set_params(context, planner=bad)) == (
        _message(lambda: da.AdaptivePathPlanner(params=bad)))
    slow = dataclasses.replace(da.RobotParams(), v_max=-1.0)
    assert _message(lambda: robot.set_params(context, robot=slow)) == (
        _message(lambda: _build("paper", [1, 1, 0], GOAL, robot=slow)))
    with pytest.raises(ValueError, match="set_params: planner.dt is the loop's period"):
        robot.set_params(context, planner=dataclasses.replace(
            da.PlannerParams(), dt=0.05))
    with pytest.raises(TypeError, match="set_params: planner must be a "
                       "PlannerParams"):
        robot.set_params(context, planner="fast")
    # Nothing was set by the refused calls: the context runs the build.
    (kept,) = da.simulate_robots(diagram, [robot], t_max=3.0,
                                 obstacles=SCENARIO.obstacles,
                                 context=context)
    (built,) = da.simulate_robots(diagram, [robot], t_max=3.0,
                                  obstacles=SCENARIO.obstacles)
    _same_run(kept, built)


def test_an_unconnected_goal_is_refused_naming_the_robot_and_the_port():
    diagram, robot = _build("paper", [2.0, 1.0, 0.0], None, name="scout")
    with pytest.raises(ValueError) as raised:
        da.simulate_robots(diagram, [robot], t_max=5.0)
    message = str(raised.value)
    assert "\n" not in message
    assert message == ("robot 'scout': its goal input port is not "
                       "connected: give add_adaptive_robot(..., goal=[u, "
                       "v]) or connect robot.goal")
    # Any runner, not only the judge's.
    with pytest.raises(ValueError, match="robot 'scout': its goal input"):
        Simulator(diagram).AdvanceTo(1.0)


def test_a_goal_that_is_not_finite_is_refused_in_the_port_and_set_goal():
    builder = DiagramBuilder()
    robot = da.add_adaptive_robot(builder, name="scout", start=[2, 1, 0],
                                  obstacles=SCENARIO.obstacles, log=True)
    source = builder.AddSystem(ConstantVectorSource([math.nan, 1.0]))
    builder.Connect(source.get_output_port(), robot.goal)
    with pytest.raises(ValueError) as raised:
        da.simulate_robots(builder.Build(), [robot], t_max=5.0)
    assert str(raised.value) == ("robot 'scout': goal must be finite, got "
                                 "[nan, 1.0]")
    diagram, robot = _build("paper", [2.0, 1.0, 0.0], GOAL, name="scout")
    context = diagram.CreateDefaultContext()
    with pytest.raises(ValueError) as raised:
        robot.set_goal(context, [math.inf, 2.0])
    assert str(raised.value) == ("robot 'scout': goal must be finite, got "
                                 "[inf, 2.0]")
    with pytest.raises(ValueError, match="robot 'q': goal must be finite"):
        _build("paper", [2.0, 1.0, 0.0], [1.0, math.nan], name="q")
    with pytest.raises(ValueError,
                       match="robot 'scout': set_start: pose must be"):
        robot.set_start(context, [1.0, math.nan, 0.0])


def test_the_monte_carlo_example_gives_what_a_build_per_start_gives(
        monkeypatch, tmp_path):
    """docs/embedding.md's MonteCarloSimulation example, as printed: each
    sample's number is ``simulate_robots``' ``goal_miss`` for a robot
    built at the start that sample drew."""
    from test_embedding import embedding_examples
    code = next(b for b in embedding_examples()
                if "MonteCarloSimulation(" in b)
    monkeypatch.chdir(tmp_path)
    namespace = {}
    exec(compile(code, "embedding.md", "exec"), namespace)
    starts, results = namespace["starts"], namespace["results"]
    assert len(starts) == len(results) == 3
    assert len({tuple(s) for s in starts}) == 3
    u0, v0, _ = SCENARIO.starts[0]
    for start, result in zip(starts, results):
        assert abs(start[0] - u0) <= 0.1 and abs(start[1] - v0) <= 0.1
        diagram, robot = _build("paper", start, SCENARIO.goal,
                                multibody=True, name="robot", obstacles=())
        (alone,) = da.simulate_robots(diagram, [robot], t_max=10.0)
        assert alone.outcome == "timeout", alone.reason
        assert result.output == pytest.approx(alone.goal_miss, abs=1e-9)
