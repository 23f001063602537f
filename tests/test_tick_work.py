"""Work a tick does not repeat: the goal's output is cached between ticks,
the blind echoes are read from the map's box of blocks round the robot,
and extended's step works its d_s out once. Each is a cost of a BARN run
(`drake-adaptive bench --barn`); these tests check what is computed, not
how long it takes."""

import math

import numpy as np

import drake_adaptive as da
from drake_adaptive.params import SonarParams
from drake_adaptive.planners import extended
from drake_adaptive.planners._echo_map import EchoMap
from drake_adaptive.systems.goal import RobotGoal_

SCENARIO = da.paper_scenarios()[0]


def test_the_goal_is_worked_out_once_a_run_not_once_a_tick(monkeypatch):
    calls = []
    impl = RobotGoal_[float]
    calc = impl._calc_goal

    def counted(self, context, output):
        calls.append(context.get_time())
        calc(self, context, output)
    monkeypatch.setattr(impl, "_calc_goal", counted)
    result = da.simulate(SCENARIO, 0, t_max=5.0)
    assert len(result.times) >= 50
    # Once for the run (and once more at most, e.g. for the judge's own
    # context): with every source as its prerequisite it was 50 and more.
    assert 1 <= len(calls) <= 2, calls


def test_points_near_holds_every_echo_point_within_reach():
    rng = np.random.default_rng(11)
    for _ in range(40):
        points = rng.uniform(-3.0, 3.0, (rng.integers(1, 300), 2))
        echo_map = EchoMap.of_points([tuple(p) for p in points])
        every = echo_map.points()
        for _ in range(10):
            pose = (*rng.uniform(-3.5, 3.5, 2), rng.uniform(-math.pi,
                                                           math.pi))
            reach = rng.uniform(0.2, 1.5)
            near = echo_map.points_near(pose, reach)
            within = every[np.hypot(every[:, 0] - pose[0],
                                    every[:, 1] - pose[1]) <= reach]
            assert {tuple(p) for p in within} <= {tuple(p) for p in near}
            # Drawn from the map: nothing that is not one of its points.
            assert {tuple(p) for p in near} <= {tuple(p) for p in every}


def test_extended_works_out_its_d_s_once_a_step(monkeypatch):
    calls = []
    gap = extended.gap_safety_distance

    def counted(*args, **kwargs):
        calls.append(1)
        return gap(*args, **kwargs)
    monkeypatch.setattr(extended, "gap_safety_distance", counted)
    sonar = SonarParams()
    planner = extended.ExtendedPlanner(sonar=sonar)
    memory = planner.initial_memory()
    # A corridor 0.9 m wide: echoes on both sides, so d_s adapts.
    ranges = [0.3, 0.65, 0.65, 0.65, 0.65, 0.65, 0.65, 0.3]
    pose, goal = (0.0, 0.0, 0.0), (5.0, 0.0)
    for _ in range(5):
        calls.clear()
        memory, _, _ = planner.step(memory, pose, ranges, goal)
        assert len(calls) == 1
        pose = (pose[0] + 0.03, 0.0, 0.0)


def test_the_blind_echoes_from_the_box_are_those_of_the_whole_map():
    """The box of blocks the planner reads covers its blind echoes' reach
    for any body: the Jackal's disc reaches past the beams' box."""
    rng = np.random.default_rng(5)
    for body in (0.2, 0.335, 0.6):
        planner = extended.ExtendedPlanner(
            robot=da.RobotParams(body_radius=body))
        found = 0
        for _ in range(30):
            points = rng.uniform(-2.0, 2.0, (400, 2))
            echo_map = EchoMap.of_points([tuple(p) for p in points])
            memory = planner.initial_memory().but(echoes=echo_map)
            pose = (*rng.uniform(-1.0, 1.0, 2),
                    rng.uniform(-math.pi, math.pi))
            got = planner._blind_echoes(memory, pose)
            every = extended._blind_array(
                pose, echo_map.points(), planner._sonar,
                planner._blind_reach, strict=True)
            assert sorted(map(tuple, got.tolist())) == sorted(
                map(tuple, every.tolist()))
            found += len(every)
        assert found > 100
