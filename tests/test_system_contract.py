"""The systems behave in any diagram: thread-safe, parameters frozen at
construction and checked like a scenario file, one rate, a goal that may
move, a planner that can be stepped alone."""

import dataclasses
import math
import pathlib
import threading

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem

import drake_adaptive as da
from drake_adaptive.systems.noise import NoiseParams, NoisyRanges, OdometryDrift
from drake_adaptive.worlds.validation import check_scenario

ROOT = pathlib.Path(__file__).resolve().parent.parent
FIG7 = ROOT / "scenarios" / "fig7_four_squares.yaml"


# --- Threads ---------------------------------------------------------------

def _run(diagram, start, t_end):
    """One run of ``diagram`` from ``start``: (final pose, pose log, mode
    log), each a fresh array."""
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    plant = da.loop.diagram.robot_system(diagram, "plant")
    plant.set_pose(plant.GetMyMutableContextFromRoot(context), start)
    simulator.AdvanceTo(t_end)
    logs = [diagram.GetSubsystemByName(name).FindLog(context).data().copy()
            for name in ("pose_log", "mode_log")]
    pose = plant.get_pose_output_port().Eval(
        plant.GetMyContextFromRoot(context)).copy()
    return pose, logs[0], logs[1]


def test_one_diagram_in_three_threads_replays_each_run_bit_for_bit():
    scenario = da.load_scenario(FIG7)
    diagram = da.build_diagram(scenario, 0)
    starts, t_end = scenario.starts, 60.0
    alone = [_run(diagram, start, t_end) for start in starts]
    # The three runs differ from each other (else the test shows nothing).
    assert not np.array_equal(alone[0][0], alone[1][0])
    assert not np.array_equal(alone[1][0], alone[2][0])
    for attempt in range(2):
        together = [None] * len(starts)
        barrier = threading.Barrier(len(starts))

        def work(k):
            barrier.wait()
            together[k] = _run(diagram, starts[k], t_end)

        threads = [threading.Thread(target=work, args=(k,))
                   for k in range(len(starts))]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        for k, (one, other) in enumerate(zip(alone, together)):
            for a, b in zip(one, other):
                assert a.shape == b.shape and np.array_equal(a, b), (
                    attempt, k, np.abs(a - b).max())


# --- Parameters copied at construction -------------------------------------

def test_changing_the_scenario_after_build_changes_no_built_system():
    scenario = da.load_scenario(FIG7)
    pristine = _run(da.build_diagram(scenario, 1), scenario.starts[1], 40.0)
    diagram = da.build_diagram(scenario, 1)
    scenario.planner.d_s = 0.5
    scenario.planner.d_n = 0.02
    scenario.sonar.max_range = 1.5
    scenario.sonar.angles_deg[0] = 0.0
    scenario.robot.v_max = 0.1
    scenario.controller.kp_heading = 9.0
    planner = da.loop.diagram.robot_system(diagram, "planner")
    assert planner.params.d_s == 0.25
    # What a property hands out is a copy too.
    planner.params.d_s = 0.5
    planner.sonar.angles_deg[0] = 0.0
    assert planner.params.d_s == 0.25
    assert planner.sonar.angles_deg[0] == -90.0
    after = _run(diagram, scenario.starts[1], 40.0)
    for a, b in zip(pristine, after):
        assert np.array_equal(a, b)


def test_sonar_max_range_is_fixed_at_construction_everywhere():
    wall = da.Box(center=[1.3, 0.0], size=[0.2, 10.0])  # face at u = 1.2
    params = da.SonarParams(beam_width_deg=0.0, rays_per_beam=1)
    ring = da.SonarRing(obstacles=[wall], sonar=params)
    params.max_range = 2.0
    # The echo at 1.0 m (from the body edge) is beyond the built d_e.
    np.testing.assert_array_equal(ring.measure((0.0, 0.0, 0.0)),
                                  np.full(8, 0.65))
    np.testing.assert_array_equal(ring.measure((-5.0, 0.0, 0.0)),
                                  np.full(8, 0.65))
    # A ring built with d_e = 2 m sees it: the lookup reach and the
    # no-echo value follow the same d_e.
    far = da.SonarRing(obstacles=[wall], sonar=params)
    ranges = far.measure((0.0, 0.0, 0.0))
    assert ranges[3] == pytest.approx(
        (1.2 - 0.2 * math.cos(math.radians(10))) / math.cos(
            math.radians(10)), abs=1e-12)
    assert ranges[0] == 2.0
    np.testing.assert_array_equal(far.measure((-5.0, 0.0, 0.0)),
                                  np.full(8, 2.0))


# --- One rate ----------------------------------------------------------------

def test_add_adaptive_robot_runs_everything_at_the_planner_period():
    builder = DiagramBuilder()
    robot = da.add_adaptive_robot(builder, name="r", start=[0.0, 0.0, 0.0],
                                  goal=[3.0, 0.0],
                                  planner=da.PlannerParams(dt=0.05))
    diagram = builder.Build()
    unique = diagram.GetUniquePeriodicDiscreteUpdateAttribute()
    assert unique is not None and unique.period_sec() == 0.05
    assert robot.sonar.sonar.period == robot.controller.period == 0.05
    assert robot.plant.period == robot.planner.params.dt == 0.05
    simulator = Simulator(diagram)
    # Past the tick at 0.05 s (events at the end time of AdvanceTo wait
    # for the next step).
    simulator.AdvanceTo(0.07)
    context = simulator.get_context()
    pose = robot.pose.Eval(robot.diagram.GetMyContextFromRoot(context))
    reference = robot.reference.Eval(
        robot.diagram.GetMyContextFromRoot(context))
    # The controller's distance gain is 1/period (ControllerParams
    # .distance_gain): the plant covers the step d_n each 0.05 s period,
    # two of them by 0.07 s. The planner stepped at 0.05 s (before the
    # plant's update there, so from the pose 0.004): its reference is d_n
    # ahead of that. At 0.1 s for all, the pose after one period would be
    # 0.004 and the reference 0.008 at the second tick only.
    assert pose[0] == pytest.approx(0.008, abs=1e-12)
    assert reference[0] == pytest.approx(0.004 + 0.004, abs=1e-12)


def test_different_periods_are_refused_naming_the_fields():
    builder = DiagramBuilder()
    with pytest.raises(ValueError, match=r"sonar\.period: 0\.1 s differs "
                       r"from planner\.dt = 0\.05 s"):
        da.add_adaptive_robot(builder, name="r", start=[0.0, 0.0, 0.0],
                              goal=[3.0, 0.0],
                              planner=da.PlannerParams(dt=0.05),
                              sonar=da.SonarParams(period=0.1))
    scenario = da.load_scenario(FIG7)
    scenario.controller.period = 0.2
    problems = [(p.field, p.message) for p in check_scenario(scenario)]
    assert problems == [("controller.period", "0.2 s differs from "
                         "planner.dt = 0.1 s: the sonar, planner, "
                         "controller and plant run at one rate")]


# --- Constructors check like a scenario file ---------------------------------

CASES = [
    ("sonar", "period", 0.0,
     lambda s: da.SonarRing(sonar=s.sonar)),
    ("sonar", "max_range", -1.0,
     lambda s: da.SceneGraphSonarRing(sonar=s.sonar)),
    ("sonar", "rays_per_beam", 0,
     lambda s: da.SonarRing(sonar=s.sonar)),
    ("robot", "v_max", -1.0,
     lambda s: da.DifferentialDrivePlant(robot=s.robot)),
    ("robot", "body_radius", 0.1,
     lambda s: da.DifferentialDrivePlant(robot=s.robot)),
    ("planner", "d_s", -1.0,
     lambda s: da.AdaptivePathPlanner(params=s.planner)),
    ("planner", "d_s", 0.7,
     lambda s: da.AdaptivePathPlanner(params=s.planner, sonar=s.sonar)),
    ("planner", "max_turn_deg", math.nan,
     lambda s: da.AdaptivePathPlanner(params=s.planner)),
    ("planner", "v_c", 0.9,
     lambda s: da.PIController(planner=s.planner, robot=s.robot)),
    ("controller", "kp_heading", 0.0,
     lambda s: da.PIController(controller=s.controller)),
    ("controller", "ki_distance", -1.0,
     lambda s: da.PIController(controller=s.controller)),
    ("noise", "miss_probability", 1.5,
     lambda s: NoisyRanges(noise=s.noise, max_range=0.65)),
    ("noise", "drift_heading", -0.1,
     lambda s: OdometryDrift(noise=s.noise)),
]


@pytest.mark.parametrize("group, field, value, build", CASES,
                         ids=[f"{g}.{f}={v}" for g, f, v, _ in CASES])
def test_constructors_raise_the_scenario_files_message(group, field, value,
                                                        build):
    scenario = da.load_scenario(FIG7)
    setattr(getattr(scenario, group), field, value)
    problems = [f"{p.field}: {p.message}" for p in check_scenario(scenario)]
    assert len(problems) == 1, problems
    assert problems[0].startswith(f"{group}.{field}: ")
    with pytest.raises(ValueError) as error:
        build(scenario)
    assert problems[0] in str(error.value)


def test_constructors_check_their_own_arguments():
    with pytest.raises(ValueError, match="period: must be > 0, got 0"):
        da.DifferentialDrivePlant(period=0.0)
    with pytest.raises(ValueError, match=r"initial_pose\[1\]: must be a "
                       "finite number, got nan"):
        da.DifferentialDrivePlant(initial_pose=(0.0, math.nan, 0.0))
    with pytest.raises(ValueError, match="tolerance: must be > 0"):
        da.SceneGraphSonarRing(tolerance=0.0)
    with pytest.raises(ValueError, match="eight sonars"):
        da.AdaptivePathPlanner(sonar=da.SonarParams(angles_deg=[0.0] * 4))
    with pytest.raises(ValueError, match="period: must be > 0"):
        NoisyRanges(noise=NoiseParams(), max_range=0.65, period=-1.0)


# --- The goal may move --------------------------------------------------------

class SwitchedGoal(LeafSystem):
    """A user's goal source: ``first`` until ``t_switch``, then ``second``."""

    def __init__(self, first, second, t_switch):
        super().__init__()
        self._goals = (list(first), list(second))
        self._t_switch = t_switch
        self.DeclareVectorOutputPort("goal", 2, self._calc)

    def _calc(self, context, output):
        output.SetFromVector(
            self._goals[int(context.get_time() >= self._t_switch)])


def _run_moved_goal(*, first, second, t_switch, t_end, obstacles=()):
    builder = DiagramBuilder()
    robot = da.add_adaptive_robot(builder, name="r", start=[0.0, 0.0, 0.0],
                                  obstacles=obstacles)
    goal = builder.AddSystem(SwitchedGoal(first, second, t_switch))
    builder.Connect(goal.get_output_port(), robot.goal)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_context()
    seen = []
    for t in np.arange(5.0, t_end + 1e-9, 5.0):
        simulator.AdvanceTo(t)
        pose = robot.pose.Eval(robot.diagram.GetMyContextFromRoot(context))
        mode = robot.mode.Eval(robot.diagram.GetMyContextFromRoot(context))
        seen.append((t, pose.copy(), da.Mode(int(mode[0]))))
    return robot, context, seen


def _distance(pose, goal):
    return math.hypot(pose[0] - goal[0], pose[1] - goal[1])


def test_goal_moved_in_free_space_is_reached():
    first, second = [2.0, 0.0], [0.5, 1.5]
    robot, context, seen = _run_moved_goal(first=first, second=second,
                                           t_switch=20.0, t_end=120.0)
    t, pose, mode = seen[-1]
    assert mode == da.Mode.GOAL_REACHED
    assert _distance(pose, second) <= da.PlannerParams().goal_tolerance
    assert robot.planner.memory_goal(
        robot.planner.GetMyContextFromRoot(context)) == tuple(second)


def test_goal_moved_after_the_first_was_reached_is_reached_too():
    first, second = [1.0, 0.0], [1.0, 1.5]
    robot, context, seen = _run_moved_goal(first=first, second=second,
                                           t_switch=60.0, t_end=160.0)
    before = [s for s in seen if s[0] < 60.0][-1]
    assert before[2] == da.Mode.GOAL_REACHED
    assert _distance(before[1], first) <= 0.05
    t, pose, mode = seen[-1]
    assert mode == da.Mode.GOAL_REACHED
    assert _distance(pose, second) <= 0.05


def test_goal_moved_behind_a_wall_is_reached():
    # The first goal draws the robot near; the new one lies behind a wall
    # across its way. The old goal's running minimum of d_ro (about 0.9 m
    # at the switch) would block leaving the wall for ever.
    wall = da.Box(center=[1.5, 1.6], size=[2.0, 0.2])
    first, second = [1.5, 0.0], [1.5, 3.0]
    robot, context, seen = _run_moved_goal(
        first=first, second=second, t_switch=15.0, t_end=400.0,
        obstacles=[wall])
    t, pose, mode = seen[-1]
    assert mode == da.Mode.GOAL_REACHED, seen[-1]
    assert _distance(pose, second) <= 0.05


def test_a_goal_jitter_below_the_tolerance_keeps_the_memory():
    planner = da.AdaptivePathPlanner()
    context = planner.CreateDefaultContext()
    planner.get_pose_input_port().FixValue(context, [0.0, 0.0, 0.0])
    planner.get_ranges_input_port().FixValue(context, [0.65] * 8)
    planner.get_goal_input_port().FixValue(context, [1.0, 0.0])
    planner.ExecuteForcedEvents(context)
    assert planner.memory(context).d_min == 1.0
    planner.get_goal_input_port().FixValue(context, [1.009, 0.0])
    planner.ExecuteForcedEvents(context)
    # Kept: the minimum over both steps, the anchor unmoved.
    assert planner.memory(context).d_min == 1.0
    assert planner.memory_goal(context) == (1.0, 0.0)
    planner.get_goal_input_port().FixValue(context, [1.02, 0.0])
    planner.ExecuteForcedEvents(context)
    assert planner.memory(context).d_min == pytest.approx(1.02)
    assert planner.memory_goal(context) == (1.02, 0.0)


# --- The planner stepped alone ------------------------------------------------

def test_planner_steps_alone_with_forced_events():
    """How a user unit-tests the planner: fix its inputs, force a step,
    read the outputs; no Simulator."""
    planner = da.AdaptivePathPlanner()
    context = planner.CreateDefaultContext()
    planner.get_pose_input_port().FixValue(context, [1.0, 1.0, 0.0])
    planner.get_goal_input_port().FixValue(context, [1.0, 3.0])
    planner.get_ranges_input_port().FixValue(context, [0.65] * 8)
    # Computing the step leaves the context alone.
    state = context.Clone().get_mutable_state()
    planner.CalcForcedUnrestrictedUpdate(context, state)
    np.testing.assert_allclose(
        state.get_discrete_state().get_vector(0).value(), [1.0, 1.004])
    np.testing.assert_array_equal(
        planner.get_reference_output_port().Eval(context), [0.0, 0.0])
    planner.ExecuteForcedEvents(context)
    np.testing.assert_allclose(
        planner.get_reference_output_port().Eval(context), [1.0, 1.004])
    assert planner.get_mode_output_port().Eval(context)[0] == (
        da.Mode.MOTION_TRACKING)
    # An echo straight ahead: avoidance, one step d_n away.
    planner.get_ranges_input_port().FixValue(
        context, [0.65, 0.65, 0.65, 0.2, 0.2, 0.65, 0.65, 0.65])
    planner.ExecuteForcedEvents(context)
    assert planner.get_mode_output_port().Eval(context)[0] == (
        da.Mode.OBSTACLE_AVOIDANCE)
    reference = planner.get_reference_output_port().Eval(context)
    assert math.hypot(reference[0] - 1.0, reference[1] - 1.0) == (
        pytest.approx(0.004))
