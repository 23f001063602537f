"""The judge's own criteria (issue 16 items 5-9): a planner parameter
cannot change what ``reached`` means, collisions are judged on the swept
body, a moving goal is judged at every sample, an undecided world stays in
the success denominator, and BARN's score is the challenge's formula."""

import math
import os
import re

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from drake_adaptive import Mode, add_adaptive_robot
from drake_adaptive.benchmarks.barn import run_barn_world
from drake_adaptive.benchmarks.summary import summarize
from drake_adaptive.geometry.obstacles import Box, Circle
from drake_adaptive.loop.judge import (
    JudgeCriteria, arc_lengths, substep_counts, swept_points)
from drake_adaptive.loop.rows import RunRow, barn_score
from drake_adaptive.loop.simulate import mean_dv, simulate, simulate_robots
from drake_adaptive.params import PlannerParams, RobotParams
from drake_adaptive.systems.plant import integrate_arc
from drake_adaptive.worlds.scenario import Scenario

from judge_feed import Feed, judge_in_batches

BARN = os.path.join(os.path.dirname(__file__), "data", "barn")


# --- Item 5: the tolerance is the judge's ----------------------------------

def test_a_planner_tolerance_cannot_make_a_barn_run_reached():
    """``--set planner.goal_tolerance=10``: the planner stops at once,
    10 m short, and believes it arrived. The judge's tolerance is its own
    (0.05 m), so the run is ``missed``, not ``reached`` (it used to be
    reached at t = 0.1 s)."""
    run = run_barn_world(BARN, 0, "paper",
                         overrides=["planner.goal_tolerance=10"],
                         check_reachability=False)
    assert run.outcome == "missed", run.reason
    assert run.sim_time < 1.0
    assert "the judge's goal tolerance 0.05 m" in run.reason
    assert run.barn_success is False


def test_simulate_takes_its_criteria_from_the_robot_not_the_planner():
    scenario = Scenario(name="open", goal=[1.0, 0.0],
                        starts=[[0.0, 0.0, 0.0]], t_max=100.0)
    scenario.planner.goal_tolerance = 0.5
    result = simulate(scenario)
    assert result.outcome == "missed"
    assert result.criteria == JudgeCriteria(body_radius=0.2)
    # The caller may hand the judge other criteria: then the same run is
    # reached, at the same tick.
    wide = simulate(scenario, criteria=JudgeCriteria(goal_tolerance=0.6))
    assert wide.outcome == "reached" and wide.ticks == result.ticks


def test_criteria_are_checked():
    with pytest.raises(ValueError, match="goal_tolerance"):
        JudgeCriteria(goal_tolerance=-1.0)
    with pytest.raises(ValueError, match="success"):
        JudgeCriteria(success="close enough")
    with pytest.raises(Exception):
        JudgeCriteria().goal_tolerance = 3.0  # frozen


def test_the_arrived_rule_needs_no_planner_claim():
    times = np.arange(0, 60) * 0.1
    poses = np.column_stack((0.04 * times * 10, np.zeros_like(times),
                             np.zeros_like(times)))
    modes = np.zeros(len(times))
    feed = Feed(times, poses, modes, (1.0, 0.0), criteria=JudgeCriteria(
        success="arrived"))
    verdict = judge_in_batches(feed, []).verdicts[0]
    assert verdict.outcome == "reached"
    # 0.4 m/s: first within 0.05 m of u = 1 at u = 0.96 (t = 2.4 s).
    assert verdict.end_time == pytest.approx(2.4)
    declared = judge_in_batches(Feed(times, poses, modes, (1.0, 0.0)), [])
    assert declared.verdicts[0].outcome is None


# --- Item 6: the swept body ------------------------------------------------

def test_swept_points_follow_the_plants_arc():
    """Between two samples the judge checks the plant's own motion: the
    arc of eq. (2) (``integrate_arc``), at sub-steps of at most 1 cm."""
    start = (0.3, -0.2, 0.7)
    v_r, v_l, b, dt = 1.0, 0.6, 0.167, 0.1
    end = integrate_arc(start, v_r, v_l, b, dt)
    poses = np.array([start, end])
    counts = substep_counts(poses, 0.01)
    # v = 0.8 m/s: 8 cm of arc, 8 steps of 1 cm.
    assert arc_lengths(poses)[0] == pytest.approx(0.08)
    assert counts.tolist() == [8]
    points, interval, s = swept_points(poses, counts)
    for point, fraction in zip(points, s):
        expected = integrate_arc(start, v_r, v_l, b, fraction * dt)
        assert point == pytest.approx(expected[:2], abs=1e-12)
    assert interval.tolist() == [0] * 8
    # Backwards and turning: the same arc.
    end = integrate_arc(start, -0.9, -0.2, b, dt)
    points, _, s = swept_points(np.array([start, end]), [5])
    for point, fraction in zip(points, s):
        assert point == pytest.approx(
            integrate_arc(start, -0.9, -0.2, b, fraction * dt)[:2],
            abs=1e-12)


def test_a_fast_robot_crossing_a_thin_wall_between_two_samples_collides():
    """At 5 m/s a sample is 0.5 m on: the body (0.4 m across) is clear of
    a 2 cm wall at every logged sample, before it and after it. The swept
    check finds the contact, at the wall."""
    times = np.arange(0, 12) * 0.1
    poses = np.column_stack((0.5 * np.arange(12), np.zeros(12),
                             np.zeros(12)))
    wall = Box(center=[2.25, 0.0], size=[0.02, 3.0])
    from drake_adaptive.geometry.obstacles import ObstacleField
    at_samples = ObstacleField([wall]).signed_distances(poses[:, :2]) - 0.2
    assert (at_samples > 0.0).all()
    feed = Feed(times, poses, np.zeros(12), (10.0, 0.0))
    verdict = judge_in_batches(feed, [3], obstacles=[wall]).verdicts[0]
    assert verdict.outcome == "collision"
    # The interval 2.0 -> 2.5 m ends at sample 5; first contact at the
    # disk's edge on the wall's face, u = 2.24 - 0.2, within 1 cm.
    assert verdict.end_time == pytest.approx(0.5)
    u = float(re.search(r"\(u, v\) = \(([0-9.]+),", verdict.reason)[1])
    assert 2.04 - 1e-3 <= u <= 2.05 + 1e-3, verdict.reason
    assert "swept between the samples at t = 0.4 and 0.5 s" in \
        verdict.reason
    assert verdict.min_clearance < 0.0


def test_two_fast_robots_passing_through_each_other_between_samples():
    """At 5 m/s each, head-on with 0.35 m between their lines: at every
    sample the disks are apart, but between t = 0.2 and 0.3 s they pass
    through each other. Both swept disks are moved together sub-step by
    sub-step: a collision for both, at the sample ending that interval."""
    times = np.arange(0, 8) * 0.1
    k = np.arange(8)
    a = np.column_stack((0.5 * k, np.zeros(8), np.zeros(8)))
    b = np.column_stack((2.25 - 0.5 * k, np.full(8, 0.35),
                         np.full(8, math.pi)))
    gaps = np.hypot(*(a[:, :2] - b[:, :2]).T) - 0.4
    assert (gaps > 0.0).all()
    feeds = [Feed(times, a, np.zeros(8), (9.0, 0.0), name="a"),
             Feed(times, b, np.zeros(8), (-9.0, 0.35), name="b")]
    va, vb = judge_in_batches(feeds, [2]).verdicts
    assert va.outcome == vb.outcome == "collision"
    assert "hit robot 'b'" in va.reason and "hit robot 'a'" in vb.reason
    assert va.end_time == vb.end_time == pytest.approx(0.3)


# --- Every motion between two samples is judged ---------------------------

def _turning_run(turn_deg):
    """One sample period (0.3 s) on an arc of radius 0.5 m, turning left
    by ``turn_deg``, from the origin heading +u; a post of 5 cm radius on
    the arc, half way round it."""
    from drake_adaptive.geometry.obstacles import ObstacleField
    b, dt, radius = 0.167, 0.3, 0.5
    omega = math.radians(turn_deg) / dt
    v = radius * omega
    start = (0.0, 0.0, 0.0)
    end = integrate_arc(start, v + omega * b, v - omega * b, b, dt)
    half = math.radians(turn_deg) / 2.0
    post = Circle(center=[radius * math.sin(half),
                          radius - radius * math.cos(half)], radius=0.05)
    poses = np.array([start, end, end])
    at_samples = ObstacleField([post]).signed_distances(poses[:, :2]) - 0.2
    assert (at_samples > 0.0).all()
    return Feed([0.0, dt, 2 * dt], poses, np.zeros(3), (5.0, 5.0),
                period=dt), post


def test_a_turn_of_more_than_half_a_turn_is_swept_the_way_it_was_driven():
    """200° in one sample, through a post: the heading as logged turns
    3.49 rad (the plant does not wrap it); wrapped, the turn would read
    -160° and the arc through the same two poses would bulge the other
    way, clear of the post (``outcome=None``, clearance 0.134 m, before
    the judge read the unwrapped turn)."""
    feed, post = _turning_run(200.0)
    assert feed.robot.pose_log.FindLog(None)._rows[2, 1] > math.pi
    verdict = judge_in_batches(feed, [], obstacles=[post]).verdicts[0]
    assert verdict.outcome == "collision", verdict
    assert verdict.end_time == pytest.approx(0.3)
    # A post where the short way round (-160°) would pass, half way: the
    # robot never went there.
    poses = feed.robot.pose_log.FindLog(None)._rows.T
    short = poses[:2].copy()
    short[1, 2] -= 2.0 * math.pi
    middle = swept_points(short, [2])[0][0]
    assert middle[0] < -0.4
    post = Circle(center=middle.tolist(), radius=0.05)
    verdict = judge_in_batches(feed, [], obstacles=[post]).verdicts[0]
    assert verdict.outcome is None and verdict.min_clearance > 0.1


def test_a_whole_turn_between_two_samples_is_refused():
    """Two poses a whole turn apart do not determine the arc (a circle of
    any radius ends where it began): the judge refuses them, and
    validation keeps every robot below half a turn a period."""
    from drake_adaptive.loop.judge import turns
    poses = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 2.0 * math.pi]])
    with pytest.raises(ValueError, match="whole turn"):
        turns(poses)
    assert turns(poses[:, :] * [1, 1, 0.99])[0] == pytest.approx(
        0.99 * 2.0 * math.pi)


def test_validation_bounds_the_turn_of_one_period():
    """v_max = 5 m/s at Δt = 0.3 s turns b = 0.167 m's robot up to 9 rad
    a period: refused, with the bound named. At Δt = 0.1 s it is 3.0 rad,
    below π: allowed."""
    from drake_adaptive.worlds.validation import check_scenario
    scenario = Scenario(name="fast", goal=[5.0, 0.0],
                        starts=[[0.0, 0.0, 0.0]], t_max=30.0)
    scenario.robot.v_max = 5.0
    scenario.planner.dt = scenario.sonar.period = 0.3
    scenario.controller.period = 0.3
    problems = [str(p) for p in check_scenario(scenario)]
    assert any("robot.v_max" in p and "half a turn" in p for p in problems), \
        problems
    scenario.planner.dt = scenario.sonar.period = 0.1
    scenario.controller.period = 0.1
    assert not [p for p in map(str, check_scenario(scenario))
                if "half a turn" in p]


def test_a_goal_crossed_between_two_samples_is_reached_when_arrived():
    """At 2 m/s a sample is 0.2 m on: the samples at u = 1.0 and 1.2 are
    both 0.1 m from the goal at u = 1.1, but the robot drove through it.
    Under ``arrived`` that is reached, at the sample ending the interval,
    the reason giving where it passed; under ``declared`` nothing (the
    planner never said so)."""
    times = np.arange(0, 12) * 0.1
    poses = np.column_stack((0.2 * np.arange(12), np.zeros(12),
                             np.zeros(12)))
    distances = np.abs(poses[:, 0] - 1.1)
    assert (distances > 0.05 + 1e-9).all()
    for boundaries in ([], [3], [6], [5, 6, 7]):
        feed = Feed(times, poses, np.zeros(12), (1.1, 0.0),
                    criteria=JudgeCriteria(success="arrived"))
        verdict = judge_in_batches(feed, boundaries).verdicts[0]
        assert verdict.outcome == "reached", (boundaries, verdict)
        assert verdict.end_time == pytest.approx(0.6)
        assert "(u, v) = (1.100, 0.000)" in verdict.reason
        assert "true distance to it 0.000 m" in verdict.reason
    declared = judge_in_batches(
        Feed(times, poses, np.zeros(12), (1.1, 0.0)), []).verdicts[0]
    assert declared.outcome is None
    # Passing 0.06 m to the side of it is not arriving.
    aside = Feed(times, poses, np.zeros(12), (1.1, 0.06),
                 criteria=JudgeCriteria(success="arrived"))
    assert judge_in_batches(aside, []).verdicts[0].outcome is None


def test_a_fast_robot_passing_a_parked_one_is_a_collision_for_both():
    """A robot at 5 m/s passes 0.35 m from a parked one (bodies 0.4 m
    across): at every sample they are apart, between two they overlap.
    The pair is checked at the finer of the two robots' sub-steps (the
    fast one's): judged at the parked robot's own (one step a sample), the
    parked robot saw nothing (``[collision, (None, 0.659)]``)."""
    times = np.arange(0, 8) * 0.1
    fast = np.column_stack((0.25 + 0.5 * np.arange(8), np.zeros(8),
                            np.zeros(8)))
    parked = np.tile([2.0, 0.35, 0.0], (8, 1))
    gaps = np.hypot(*(fast[:, :2] - parked[:, :2]).T) - 0.4
    assert (gaps > 0.0).all()
    for boundaries in ([], [2], [4]):
        feeds = [Feed(times, fast, np.zeros(8), (9.0, 0.0), name="fast"),
                 Feed(times, parked, np.zeros(8), (9.0, 0.35),
                      name="parked")]
        verdicts = judge_in_batches(feeds, boundaries).verdicts
        assert [v.outcome for v in verdicts] == ["collision"] * 2, verdicts
        assert verdicts[0].end_time == verdicts[1].end_time == \
            pytest.approx(0.4)
        assert verdicts[1].min_clearance < 0.0


def _blind_fast_robot(obstacles):
    """A robot whose sonars see nothing, at 5 m/s (v_max 5, d_n 0.5),
    straight at (6, 0), judged in ``obstacles``."""
    builder = DiagramBuilder()
    planner = PlannerParams(d_n=0.5)
    robot = add_adaptive_robot(builder, name="fast", start=[0.0, 0.0, 0.0],
                               goal=[6.0, 0.0], robot=RobotParams(v_max=5.0),
                               planner=planner, log=True)
    [result] = simulate_robots(builder.Build(), [robot], t_max=30.0,
                               obstacles=obstacles)
    return result


def test_a_closed_loop_run_through_a_thin_wall_is_a_collision():
    """The same with the real loop (plant, planner, controller): the wall
    is put where two consecutive samples of the run are more than the
    body and the wall apart, so no sample touches it."""
    free = _blind_fast_robot([])
    assert free.outcome == "reached"
    steps = np.diff(free.poses[:, 0])
    k = int(np.argmax(steps))
    assert steps[k] > 0.45
    middle = 0.5 * (free.poses[k, 0] + free.poses[k + 1, 0])
    wall = Box(center=[float(middle), 0.0], size=[0.02, 3.0])
    from drake_adaptive.geometry.obstacles import ObstacleField
    gaps = ObstacleField([wall]).signed_distances(free.poses[:, :2]) - 0.2
    assert (gaps > 0.0).all()
    hit = _blind_fast_robot([wall])
    assert hit.outcome == "collision", hit.reason
    assert hit.sim_time == pytest.approx(free.times[k + 1])


def test_scene_graph_geometry_is_judged_by_its_footprint_in_height():
    """A box 0.1 m tall (below the sonar plane) is found wherever the
    body disk overlaps its footprint; a box hanging above the body
    (0.5-0.6 m) is no obstacle to it."""
    from pydrake.geometry import (
        Box as BoxShape, GeometryInstance, ProximityProperties,
        SceneGraph)
    from pydrake.math import RigidTransform
    from drake_adaptive.loop.judge import SceneGraphWorld
    builder = DiagramBuilder()
    scene_graph = builder.AddSystem(SceneGraph())
    source = scene_graph.RegisterSource("world")
    for name, z in (("low", 0.05), ("high", 0.55)):
        instance = GeometryInstance(
            RigidTransform([1.0 if name == "low" else 3.0, 0.0, z]),
            BoxShape(0.2, 0.2, 0.1), name)
        instance.set_proximity_properties(ProximityProperties())
        scene_graph.RegisterAnchoredGeometry(source, instance)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    world = SceneGraphWorld(scene_graph)
    points = np.array([[0.7, 0.0], [0.75, 0.0], [0.9, 0.15], [3.0, 0.0]])
    distances = world.signed_distances(points, context) - 0.2
    assert distances[0] == pytest.approx(0.0, abs=1e-12)
    assert distances[1] == pytest.approx(-0.05)
    assert distances[2] < 0.0          # the footprint's corner region
    assert distances[3] > 1.5          # under the hanging box: free


def test_a_low_box_the_sonars_cannot_see_is_hit_at_its_footprint():
    """A box 0.1 m tall in a SceneGraph world, under the sonar plane
    (0.15 m): the robot drives into it. The collision is the first sample
    whose body disk overlaps the box's footprint (a point probe at 0.15 m
    found it only about 1 cm deep)."""
    from drake_adaptive.geometry.obstacles import ObstacleField
    from drake_adaptive.worlds.multibody import add_scenario_world
    box = Box(center=[1.0, 0.0], size=[0.2, 1.0])
    scenario = Scenario(name="low", goal=[2.0, 0.0],
                        starts=[[0.0, 0.0, 0.0]], obstacles=[box])
    builder = DiagramBuilder()
    _, scene_graph = add_scenario_world(builder, scenario, height=0.1)
    robot = add_adaptive_robot(builder, name="r", start=[0.0, 0.0, 0.0],
                               goal=[2.0, 0.0], scene_graph=scene_graph,
                               log=True)
    [result] = simulate_robots(builder.Build(), [robot], t_max=100.0)
    assert result.outcome == "collision", result.reason
    footprint = ObstacleField([box]).signed_distances(
        result.poses[:, :2]) - 0.2
    assert (footprint[:-1] >= 0.0).all() and footprint[-1] < 0.0
    assert footprint[-1] > -0.005


# --- Item 7: a goal that moves ---------------------------------------------

def test_a_gliding_goal_is_judged_where_it_was_at_each_sample():
    """The goal glides 1 mm a tick along +v; the robot catches it and its
    planner says GOAL_REACHED. Judged against the goal at that sample it
    is ``reached``; against the goal at the 5 s check (up to 5 cm on) it
    was a false ``missed``."""
    builder = DiagramBuilder()
    robot = add_adaptive_robot(builder, name="r", start=[0.0, 0.0, 0.0],
                               log=True)
    t_end = 300.0
    glide = builder.AddSystem(TrajectorySource(
        PiecewisePolynomial.FirstOrderHold(
            [0.0, t_end], np.array([[1.0, 1.0], [0.0, 0.01 * t_end]]))))
    builder.Connect(glide.get_output_port(), robot.goal)
    [result] = simulate_robots(builder.Build(), [robot], t_max=t_end)
    assert result.outcome == "reached", result.reason
    k = len(result.times) - 1
    assert result.modes[k] == Mode.GOAL_REACHED
    goal_then = np.array([1.0, 0.01 * result.times[k]])
    assert math.dist(result.poses[k, :2], goal_then) <= 0.05 + 1e-9
    # The goal at the end of the 5 s batch was well off.
    later = np.array([1.0, 0.01 * (5.0 * math.ceil(result.times[k] / 5.0))])
    assert math.dist(result.poses[k, :2], later) > 0.05


# --- Item 8: undecided reachability -----------------------------------------

def _run(outcome, reachable, certain, **extra):
    return RunRow(suite="barn", world="barn_0", planner="p",
                  outcome=outcome, reachable=reachable,
                  reachability_certain=certain, **extra)


def test_an_undecided_world_stays_in_the_denominator():
    runs = [_run("reached", True, True),
            _run("stuck", None, None),        # not decided at all
            _run("stuck", False, False),      # the two grids disagree
            _run("stuck", False, True)]       # proved unreachable
    summary = summarize(runs)
    assert summary["reachable"] == 3
    assert summary["success"] == pytest.approx(1 / 3)
    assert summary["right_refusals"] == 1
    assert summary["uncertain_reachability"] == 2


# --- Item 9: BARN's metrics -------------------------------------------------

@pytest.mark.parametrize("time, expected", [
    (7.0, 0.5),      # faster than 2 T_opt: clipped to 2 T_opt
    (10.0, 0.5),
    (20.0, 0.25),    # T_opt / T
    (40.0, 0.125),   # 8 T_opt
    (90.0, 0.125)])  # slower than 8 T_opt: clipped
def test_barn_score_is_the_challenges_formula(time, expected):
    # A 10 m reference at 2 m/s: T_opt = 5 s.
    assert barn_score(True, time, 10.0, 2.0) == pytest.approx(expected)


def test_barn_score_of_a_failure_is_zero_and_at_the_robots_speed():
    assert barn_score(False, 20.0, 10.0, 2.0) == 0.0
    assert math.isnan(barn_score(None, 20.0, 10.0, 2.0))
    # v_max 0.4 m/s: T_opt = 25 s; 100 s is 4 T_opt.
    assert barn_score(True, 100.0, 10.0, 0.4) == pytest.approx(0.25)
    run = _run("reached", True, True, barn_success=True, barn_time=100.0,
               reference_length=10.0, v_max=0.4)
    assert run.barn_score == pytest.approx(0.25)
    assert run.barn_score_2ms == pytest.approx(5.0 / 40.0)
    failed = _run("stuck", True, True, barn_success=False,
                  reference_length=10.0, v_max=0.4)
    summary = summarize([run, failed])
    assert summary["mean_barn_score"] == pytest.approx(0.125)
    assert summary["barn_success"] == pytest.approx(0.5)


def _straight(speed=0.4, count=60):
    times = np.arange(count) * 0.1
    poses = np.column_stack((speed * times, np.zeros(count),
                             np.zeros(count)))
    return times, poses


def test_barn_success_is_within_1_m_before_any_collision():
    times, poses = _straight()
    modes = np.zeros(len(times))
    # Goal at u = 2: within 1 m from u = 1 (t = 2.5 s); a post at u = 2.
    post = [Circle(center=[2.0, 0.0], radius=0.05)]
    verdict = judge_in_batches(Feed(times, poses, modes, (2.0, 0.0)), [],
                               obstacles=post).verdicts[0]
    assert verdict.outcome == "collision"
    assert verdict.barn_time == pytest.approx(2.5)
    assert verdict.barn_success
    # The post before the 1 m circle: a collision, never a BARN success.
    early = [Circle(center=[0.8, 0.0], radius=0.05)]
    verdict = judge_in_batches(Feed(times, poses, modes, (2.0, 0.0)), [],
                               obstacles=early).verdicts[0]
    assert verdict.outcome == "collision" and verdict.barn_time is None
    assert not verdict.barn_success
    # Past BARN's time limit: arrived, but not a BARN success.
    late = JudgeCriteria(barn_time_limit=2.0)
    verdict = judge_in_batches(Feed(times, poses, modes, (2.0, 0.0),
                                    criteria=late), []).verdicts[0]
    assert verdict.barn_time == pytest.approx(2.5)
    assert not verdict.barn_success


def test_mean_dv_is_the_mean_wheel_step_per_tick():
    wheels = [[0.0, 0.0], [0.2, 0.1], [0.2, 0.3], [0.0, 0.3]]
    # |Δ|: (0.2, 0.1), (0, 0.2), (0.2, 0): mean 0.7 / 6.
    assert mean_dv(wheels) == pytest.approx(0.7 / 6)
    assert math.isnan(mean_dv([[0.1, 0.1]]))
