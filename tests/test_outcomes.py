"""Every kind of run ends with an honest outcome, with the time and place
it was decided: scenario worlds through ``simulate``, SceneGraph and
SDFormat worlds and several robots through ``simulate_robots``; a stop
requested by any system is a ``fault`` naming it; bad inputs are refused
with a ValueError naming the argument. The judge's rules on real logs, tick
by tick: tests/test_judge.py."""

import math

import numpy as np
import pytest
from pydrake.geometry import SceneGraph
from pydrake.systems.framework import DiagramBuilder, EventStatus, LeafSystem

from drake_adaptive import (
    OUTCOMES, Box, Circle, Mode, RobotParams, Scenario, SonarParams,
    StuckRule, add_adaptive_robot, add_scenario_world, add_sdf_world,
    build_diagram, load_scenario, simulate, simulate_robots, write_sdf)
from drake_adaptive.loop import robots as robots_module
from drake_adaptive.loop.rows import SIMULATE_COLUMNS
from drake_adaptive.planners._base import SonarPlanner
from drake_adaptive.worlds.validation import ScenarioValidationError


def _where_matches(result):
    """The reason's place is the robot's (true) place at the end."""
    u, v = result.end_pose[:2]
    assert f"({u:.3f}, {v:.3f})" in result.reason
    assert f"t = {result.sim_time:.1f} s" in result.reason


def _post(**sonar):
    """A post in the 20° blind gap dead ahead of a one-ray-per-sonar ring:
    never seen, driven into."""
    return Scenario(
        name="post", goal=[3.0, 0.0], starts=[[0.0, 0.0, 0.0]],
        obstacles=[Circle(center=[1.5, 0.0], radius=0.01)], t_max=200.0,
        sonar=SonarParams(beam_width_deg=0.0, **sonar))


def test_reached_is_the_truth(paper_scenario_path):
    result = simulate(load_scenario(paper_scenario_path("fig8_u_shapes")))
    assert result.outcome == "reached"
    miss = math.hypot(result.end_pose[0] - 3.0, result.end_pose[1] - 5.5)
    assert result.goal_miss == pytest.approx(miss, abs=1e-12)
    assert miss <= 0.05 + 1e-9
    assert result.modes[-1] == Mode.GOAL_REACHED
    assert (result.modes[:-1] != Mode.GOAL_REACHED).all()
    row = result.row().as_dict(SIMULATE_COLUMNS)
    assert row["goal_miss"] == round(miss, 6)
    _where_matches(result)


def test_collision_with_an_obstacle_the_sonars_cannot_see():
    result = simulate(_post())
    assert result.outcome == "collision"
    assert result.min_clearance < 0.0
    # Judged at the first sample inside: one step earlier it was clear.
    assert 1.5 - 0.01 - 0.2 - 0.005 < result.end_pose[0] <= 1.5 - 0.2
    clear = np.hypot(result.poses[:-1, 0] - 1.5, result.poses[:-1, 1])
    assert (clear >= 0.21).all()
    _where_matches(result)


def test_timeout(paper_scenario_path):
    result = simulate(load_scenario(paper_scenario_path("fig8_u_shapes")),
                      t_max=20.0)
    assert result.outcome == "timeout"
    assert result.sim_time == pytest.approx(20.0, abs=0.11)
    assert "t_max = 20 s" in result.reason
    assert result.goal_miss == pytest.approx(math.hypot(
        result.end_pose[0] - 3.0, result.end_pose[1] - 5.5))


def test_stuck_going_round_a_closed_ring():
    """The object sits inside a closed ring of walls: the robot follows the
    ring round and round. The loop rule says so after about one lap, long
    before the no-progress window (400 s) or t_max."""
    walls = [Box(center=[3.0, 3.7], size=[1.6, 0.2]),
             Box(center=[3.0, 2.3], size=[1.6, 0.2]),
             Box(center=[2.3, 3.0], size=[0.2, 1.6]),
             Box(center=[3.7, 3.0], size=[0.2, 1.6])]
    scenario = Scenario(name="ring", goal=[3.0, 3.0],
                        starts=[[0.5, 0.5, 0.0]], obstacles=walls,
                        t_max=1500.0)
    result = simulate(scenario)
    assert result.outcome == "stuck"
    assert "going round a loop" in result.reason
    assert result.sim_time < 400.0
    assert result.min_clearance > 0.0
    _where_matches(result)


def test_a_noisy_run_that_believes_it_arrived_is_missed():
    from drake_adaptive.worlds.random_worlds import (
        WorldOptions, noisy, random_world)
    scenario = random_world(0, WorldOptions(), noise=noisy(0))
    result = simulate(scenario)
    assert result.outcome == "missed"
    assert result.modes[-1] == Mode.GOAL_REACHED
    assert result.goal_miss > scenario.planner.goal_tolerance
    assert f"the true robot is {result.goal_miss:.3f} m from it" \
        in result.reason
    _where_matches(result)


class _PoseGoesNaN(LeafSystem):
    """Stands in for the odometry: the true pose, then NaN from t = 5 s."""

    def __init__(self, *, noise, half_axle, period):
        super().__init__()
        self._input = self.DeclareVectorInputPort("pose", 3)
        self._output = self.DeclareVectorOutputPort("pose", 3, self._calc)

    def get_input_port(self):
        return self._input

    def get_output_port(self):
        return self._output

    def _calc(self, context, output):
        pose = self._input.Eval(context)
        output.SetFromVector(pose if context.get_time() < 5.0 - 1e-9 else
                             np.full(3, np.nan))


def test_fault_when_the_planner_stops_on_a_nan_pose(paper_scenario_path,
                                                     monkeypatch):
    monkeypatch.setattr(robots_module, "OdometryDrift", _PoseGoesNaN)
    scenario = load_scenario(paper_scenario_path("fig8_u_shapes"))
    scenario.noise.drift_distance = 0.01  # Puts the stand-in in the loop.
    result = simulate(scenario)
    assert result.outcome == "fault"
    assert result.reason.startswith("planner stopped the run at t = 5.0 s")
    assert "pose input is not finite" in result.reason
    assert result.sim_time == pytest.approx(5.0, abs=1e-6)
    assert np.isfinite(result.poses).all()
    assert np.isfinite(result.wheel_velocities).all()


class _Watchdog(LeafSystem):
    """A user's system that stops the run at ``at`` (s)."""

    def __init__(self, at):
        super().__init__()
        self._at = at
        self.DeclarePeriodicPublishEvent(0.5, 0.0, self._check)

    def _check(self, context):
        if context.get_time() >= self._at - 1e-9:
            return EventStatus.ReachedTermination(self, "battery flat")
        return EventStatus.Succeeded()


def test_a_stop_requested_by_any_system_is_a_fault_naming_it():
    builder = DiagramBuilder()
    robot = add_adaptive_robot(builder, name="r", start=[0.0, 0.0, 0.0],
                               goal=[5.0, 0.0], log=True)
    builder.AddNamedSystem("watchdog", _Watchdog(7.0))
    diagram = builder.Build()
    [result] = simulate_robots(diagram, [robot], t_max=100.0)
    assert result.outcome == "fault"
    assert result.reason == ("watchdog stopped the run at t = 7.0 s: "
                             "battery flat")
    assert result.sim_time == pytest.approx(7.0)
    assert result.robot == "r"
    assert result.row().as_dict(SIMULATE_COLUMNS)["robot"] == "r"


def test_a_stop_after_the_judge_decided_keeps_the_judges_outcome():
    """The robot reaches the object at t = 26.4 s, after the judge's check
    at 25 s; the watchdog stops the run at 27.5 s, before the check at
    30 s: the logs already hold the arrival, so the run is ``reached``."""
    builder = DiagramBuilder()
    robot = add_adaptive_robot(builder, name="r", start=[0.0, 0.0, 0.0],
                               goal=[1.1, 0.0], log=True)
    builder.AddNamedSystem("watchdog", _Watchdog(27.5))
    [result] = simulate_robots(builder.Build(), [robot], t_max=100.0)
    assert result.outcome == "reached", result.reason
    assert result.sim_time == pytest.approx(26.4)


def _scene_graph_post(world):
    """The post world as SceneGraph geometry, one robot sensing it
    through SceneGraph."""
    scenario = _post()
    builder = DiagramBuilder()
    if world == "scenario":
        _, scene_graph = add_scenario_world(builder, scenario)
    else:
        _, scene_graph = add_sdf_world(builder, world)
    robot = add_adaptive_robot(
        builder, name="r", start=scenario.starts[0], goal=scenario.goal,
        scene_graph=scene_graph, sonar=scenario.sonar, log=True)
    return builder.Build(), robot


def test_collision_in_a_scene_graph_world_is_judged_on_its_geometry():
    analytic = simulate(_post())
    diagram, robot = _scene_graph_post("scenario")
    [result] = simulate_robots(diagram, [robot], t_max=200.0)
    assert result.outcome == "collision"
    assert "hit an obstacle" in result.reason
    # Same world, same blind gap: the same first tick inside.
    assert result.ticks == analytic.ticks
    assert result.min_clearance < 0.0
    _where_matches(result)


def test_collision_in_an_sdformat_world(tmp_path):
    path = write_sdf(_post().obstacles, tmp_path / "post.sdf")
    diagram, robot = _scene_graph_post(path)
    [result] = simulate_robots(diagram, [robot], t_max=200.0)
    assert result.outcome == "collision"
    assert 1.5 - 0.01 - 0.2 - 0.005 < result.end_pose[0] <= 1.5 - 0.2


def test_two_robots_that_cannot_see_each_other_collide_head_on():
    """Analytic sonars see no other robot: driving head-on, the two body
    disks meet, a collision for both at the first tick they overlap."""
    builder = DiagramBuilder()
    robots = [add_adaptive_robot(builder, name="a", start=[0.0, 0.0, 0.0],
                                 goal=[3.0, 0.0], log=True),
              add_adaptive_robot(builder, name="b", start=[3.0, 0.0, math.pi],
                                 goal=[0.0, 0.0], log=True)]
    a, b = simulate_robots(builder.Build(), robots, t_max=200.0)
    assert (a.outcome, b.outcome) == ("collision", "collision")
    assert "hit robot 'b'" in a.reason and "hit robot 'a'" in b.reason
    assert a.ticks == b.ticks
    gap = np.hypot(*(a.poses[:, :2] - b.poses[:, :2]).T)
    assert gap[-1] < 0.4 <= gap[:-1].min()
    assert a.min_clearance == pytest.approx(gap[-1] - 0.4)


def test_two_robots_crossing_in_one_scene_graph_both_reach():
    builder = DiagramBuilder()
    scene_graph = builder.AddSystem(SceneGraph())
    # a runs left to right along v = 2; b runs up along u = 2.5 and reaches
    # the crossing about 15 s after a, so it meets a passing in front of it.
    robots = [
        add_adaptive_robot(builder, name="a", start=[0.5, 2.0, 0.0],
                           goal=[4.5, 2.0], scene_graph=scene_graph,
                           log=True),
        add_adaptive_robot(builder, name="b", start=[2.5, -0.6, math.pi / 2],
                           goal=[2.5, 4.0], scene_graph=scene_graph,
                           log=True),
    ]
    results = simulate_robots(builder.Build(), robots, t_max=600.0)
    for result, goal in zip(results, ((4.5, 2.0), (2.5, 4.0))):
        assert result.outcome == "reached", result.reason
        assert result.goal_miss == pytest.approx(
            math.dist(result.end_pose[:2], goal))
        # The other robot is the only thing near: min_clearance is to it.
        assert 0.0 < result.min_clearance < 1.0
    a, b = results
    # b had to go round a.
    assert (b.modes == Mode.OBSTACLE_AVOIDANCE).sum() > 10
    n = min(len(a.poses), len(b.poses))
    gap = np.hypot(*(a.poses[:n, :2] - b.poses[:n, :2]).T)
    assert gap.min() > 2 * RobotParams().body_radius


# --- Inputs are checked before anything is simulated --------------------

@pytest.mark.parametrize("t_max", [-5.0, 0.0, math.nan, math.inf, "soon"])
def test_a_bad_t_max_is_a_value_error_naming_it(paper_scenario_path, t_max):
    scenario = load_scenario(paper_scenario_path("fig10_mixed_shapes"))
    with pytest.raises(ValueError, match="t_max"):
        simulate(scenario, t_max=t_max)
    builder = DiagramBuilder()
    robot = add_adaptive_robot(builder, name="r", start=[0, 0, 0],
                               goal=[1, 0], log=True)
    with pytest.raises(ValueError, match="t_max"):
        simulate_robots(builder.Build(), [robot], t_max=t_max)


@pytest.mark.parametrize("index", [-1, 1, 2.5, "0", True])
def test_a_bad_start_index_is_a_value_error_naming_it(paper_scenario_path,
                                                      index):
    scenario = load_scenario(paper_scenario_path("fig10_mixed_shapes"))
    for call in (simulate, build_diagram):
        with pytest.raises(ValueError, match="start_index"):
            call(scenario, index)


def test_a_scenario_changed_in_python_is_checked_like_a_file(
        paper_scenario_path):
    scenario = load_scenario(paper_scenario_path("fig10_mixed_shapes"))
    scenario.planner.goal_tolerance = -1.0
    with pytest.raises(ScenarioValidationError,
                       match="planner.goal_tolerance"):
        simulate(scenario)
    scenario = load_scenario(paper_scenario_path("fig10_mixed_shapes"))
    scenario.starts[0] = [float("nan"), 0.0, 0.0]
    with pytest.raises(ValueError, match=r"starts\[0\]"):
        build_diagram(scenario)


def test_simulate_robots_refuses_robots_it_cannot_judge():
    builder = DiagramBuilder()
    bare = add_adaptive_robot(builder, name="bare", start=[0, 0, 0],
                              goal=[1, 0])
    diagram = builder.Build()
    with pytest.raises(ValueError, match="log=True"):
        simulate_robots(diagram, [bare], t_max=10.0)
    with pytest.raises(ValueError, match="at least one"):
        simulate_robots(diagram, [], t_max=10.0)
    other = DiagramBuilder()
    stranger = add_adaptive_robot(other, name="x", start=[0, 0, 0],
                                  goal=[1, 0], log=True)
    other.Build()
    with pytest.raises(ValueError, match="not in the diagram"):
        simulate_robots(diagram, [stranger], t_max=10.0)


def test_every_outcome_is_documented_in_the_judge():
    from drake_adaptive.loop import judge
    for outcome in OUTCOMES:
        assert f"``{outcome}``" in judge.__doc__, outcome


class _SpinningPlanner(SonarPlanner):
    """A planner that turns on the spot for ever (the paper's own planner
    leaves self-rotation after one full turn, planners/paper.py, so the
    spin rule guards planners chosen by name)."""

    def initial_memory(self):
        return None

    def step(self, memory, pose, ranges, goal):
        return memory, Mode.SELF_ROTATION_CCW, (pose[0], pose[1])


def test_a_planner_that_spins_for_ever_is_stuck_by_the_spin_rule(
        monkeypatch):
    monkeypatch.setattr(robots_module, "_make_planner",
                        lambda **_: _SpinningPlanner())
    scenario = Scenario(name="open", goal=[3.0, 0.0],
                        starts=[[0.0, 0.0, 0.0]], t_max=300.0)
    result = simulate(scenario)
    assert result.outcome == "stuck", result.reason
    assert result.reason.startswith("spinning in self-rotation: turned")
    # Stuck at the first sample past one turn and 30° (before the loop
    # rule's 60 s could say it), not one tick later.
    turned = np.abs(result.poses[:, 2] - result.poses[0, 2])
    limit = 2 * math.pi + math.radians(30.0)
    assert turned[-1] > limit >= turned[-2]
    assert result.sim_time < StuckRule().loop_after


def test_simulate_refuses_a_diagram_without_logs(paper_scenario_path):
    scenario = load_scenario(paper_scenario_path("fig10_mixed_shapes"))
    with pytest.raises(ValueError, match="pose_log"):
        simulate(scenario, diagram=build_diagram(scenario, log=False))


def test_a_second_robot_of_the_same_name_is_a_value_error():
    builder = DiagramBuilder()
    add_adaptive_robot(builder, name="a", start=[0, 0, 0], goal=[1, 0])
    with pytest.raises(ValueError, match="'a'.*unique"):
        add_adaptive_robot(builder, name="a", start=[1, 1, 0], goal=[0, 0])
    builder.Build()  # The first robot alone still builds.
