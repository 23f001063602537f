"""The contract every registered planner keeps (ports, names, sizes, update,
state in the Context, free-space run, nothing but its ports), and the
registry's wiring into scenarios, diagrams and the command line."""

import dataclasses
import inspect
import math
import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

import drake_adaptive as da
from drake_adaptive.mode import Mode
from drake_adaptive.params import EXTENDED_A_MAX, PlannerParams, SonarParams
from drake_adaptive.planners import (
    make_planner, planner_class, planner_description, planner_names)
from drake_adaptive.worlds.validation import (
    ScenarioValidationError, validate_scenario)

NAMES = planner_names()


def test_registry_names_and_default():
    assert NAMES[0] == "paper"
    assert {"paper", "extended", "bug2", "tangent-bug", "vfh"} <= set(NAMES)
    for name in NAMES:
        assert planner_description(name)
    with pytest.raises(ValueError, match="unknown planner 'nope'"):
        make_planner("nope")


@pytest.mark.parametrize("kind", NAMES)
def test_ports_names_sizes_and_docstring(kind):
    planner = make_planner(kind, params=PlannerParams(), sonar=SonarParams())
    inputs = {planner.get_input_port(i).get_name():
              planner.get_input_port(i).size()
              for i in range(planner.num_input_ports())}
    outputs = {planner.get_output_port(i).get_name():
               planner.get_output_port(i).size()
               for i in range(planner.num_output_ports())}
    assert inputs == {"pose": 3, "ranges": 8, "goal": 2}  # the paper's
    assert outputs == {"reference": 2, "mode": 1}
    assert planner.get_pose_input_port().get_name() == "pose"
    assert planner.get_reference_output_port().get_name() == "reference"
    doc = planner_class(kind).__doc__
    assert ".. pydrake_system::" in doc
    # Keyword-only constructor taking nothing but the parameters (the
    # robot's too, for a planner that paces itself by it): no map.
    parameters = inspect.signature(planner_class(kind)).parameters
    assert {"params", "sonar"} <= set(parameters) <= {
        "params", "sonar", "robot"}
    assert all(q.kind == q.KEYWORD_ONLY for q in parameters.values())


# --- Any ring -----------------------------------------------------------

ANY_RING = [k for k in NAMES if k != "paper"]


def _ring(name):
    if name == "three":
        return SonarParams(angles_deg=[-60.0, 0.0, 60.0])
    sonar = SonarParams().with_ring(name)
    # A laser reads farther than a sonar.
    return dataclasses.replace(sonar, max_range=2.0) if (
        name == "laser270") else sonar


def test_only_the_paper_planner_refuses_another_ring_in_one_line():
    for ring in ("three", "ring16", "laser270"):
        with pytest.raises(ValueError) as refused:
            make_planner("paper", sonar=_ring(ring))
        message = str(refused.value)
        assert "\n" not in message
        assert "needs the paper's eight sonars" in message
        assert f"got {len(_ring(ring).angles_deg)}" in message
        for kind in ANY_RING:
            make_planner(kind, sonar=_ring(ring))
    # The default ring is the paper's: every planner takes it.
    assert make_planner("paper").get_ranges_input_port().size() == 8


@pytest.mark.parametrize("ring", ["three", "ring16", "laser270"])
@pytest.mark.parametrize("kind", ANY_RING)
def test_a_ring_of_any_length_through_the_planner(kind, ring):
    """The ranges port is the ring's width, and the planner drives to a
    goal in free space on it (every beam reads d_e)."""
    sonar = _ring(ring)
    planner = make_planner(kind, sonar=sonar)
    assert planner.get_ranges_input_port().size() == len(sonar.angles_deg)
    scenario = da.Scenario(name=f"free_{kind}", goal=[2.0, 1.0],
                           starts=[[0.0, 0.0, 0.3]], t_max=200.0,
                           planner_kind=kind, sonar=sonar)
    result = da.simulate(scenario)
    assert result.outcome == "reached", result.reason
    assert result.ranges.shape[1] == len(sonar.angles_deg)


AROUND = {("extended", "ring16"), ("extended", "laser270"),
          ("bug2", "ring16"), ("bug2", "laser270"),
          ("tangent-bug", "ring16"), ("tangent-bug", "three")}
"""(planner, ring) pairs that go round the wall of
:func:`test_a_ring_goes_round_a_wall` (measured: VFH is stuck there on
every ring, the paper's too; TangentBug on the laser and extended and
Bug2 on three sensors run out of time)."""


@pytest.mark.parametrize("kind, ring", sorted(AROUND))
def test_a_ring_goes_round_a_wall(kind, ring):
    scenario = da.Scenario(
        name="wall", goal=[4.0, 0.0], starts=[[0.0, 0.05, 0.0]],
        obstacles=[da.Box(center=[2.0, 0.0], size=[0.3, 1.2])],
        t_max=200.0, planner_kind=kind, sonar=_ring(ring))
    result = da.simulate(scenario)
    assert result.outcome == "reached", result.reason


def test_the_paper_ring_layout_is_the_papers_sensors():
    """The rules that read any ring name, on the paper's eight, exactly
    the sonars the paper's rules name."""
    from drake_adaptive.planners.paper import TURN_AREAS, ring_layout
    layout = ring_layout(SonarParams())
    assert layout.left == (0, 1, 2, 3) and layout.right == (4, 5, 6, 7)
    assert {t: tuple(a) for t, a in TURN_AREAS.items()} == layout.areas
    assert layout.front == (2, 3, 4, 5) and layout.flank == (1, 6)
    assert layout.span == tuple(range(8))


def test_another_ring_layout_reads_its_sensors_by_angle():
    from drake_adaptive.planners.paper import (
        LEFT_TURN, RIGHT_TURN, ring_layout, turn_command)
    ring16 = SonarParams().with_ring("ring16")
    layout = ring_layout(ring16)
    # The rear array (s9..s16) is behind the paper's ±90° span but for
    # its two 90° sensors, which sit where s1 and s8 do.
    assert layout.span == tuple(range(9)) + (15,)
    assert layout.left == (0, 1, 2, 3, 15)
    assert layout.areas[LEFT_TURN] == (3, 4, 5, 6, 7, 8)
    laser = ring_layout(SonarParams().with_ring("laser270"))
    # ±90° of the 270°: 480 of the 720 beams; ±30° in front: 160.
    assert len(laser.span) == 480 and len(laser.front) == 160
    assert len(laser.left) == len(laser.right) == 240
    d_m = [0.0] * 720
    d_m[laser.right[-1]] = 0.1  # an echo on the right: turn left
    assert turn_command(d_m, laser) == LEFT_TURN
    assert turn_command([0.0] * 720, laser) == RIGHT_TURN


def test_bug2_is_blocked_by_a_front_echo_of_any_ring_only():
    from drake_adaptive.planners.bug2 import blocked
    params = PlannerParams()
    for name in ("ring16", "laser270"):
        sonar = _ring(name)
        angles = sonar.angles_deg
        ranges = [sonar.max_range] * len(angles)
        assert not blocked(ranges, params=params, sonar=sonar)
        ahead = min(range(len(angles)), key=lambda i: abs(angles[i]))
        behind = max(range(len(angles)), key=lambda i: abs(angles[i]))
        near = list(ranges)
        near[behind] = 0.05
        assert not blocked(near, params=params, sonar=sonar)
        # Abeam (90°) is no hit however near; at 50° (s2, s7) within
        # d_s/2 only.
        side = min(range(len(angles)), key=lambda i: abs(angles[i] - 90.0))
        near[side] = 0.05
        assert not blocked(near, params=params, sonar=sonar)
        flank = min(range(len(angles)), key=lambda i: abs(angles[i] - 45.0))
        near[flank] = 0.6 * params.d_s
        assert not blocked(near, params=params, sonar=sonar)
        near[flank] = 0.4 * params.d_s
        assert blocked(near, params=params, sonar=sonar)
        near[flank] = sonar.max_range
        near[ahead] = 0.05
        assert blocked(near, params=params, sonar=sonar)


def test_vfh_marks_the_echo_of_a_rear_sonar():
    from drake_adaptive.planners import vfh
    sonar = SonarParams().with_ring("ring16")
    planner = make_planner("vfh", sonar=sonar)
    memory = planner.initial_memory()
    ranges = [sonar.max_range] * 16
    ranges[11] = 0.3  # s12 looks 170° clockwise: behind, a little left
    memory, _, _ = planner.step(memory, (0.0, 0.0, 0.0), ranges, (3.0, 0.0))
    angle = -math.radians(170.0)
    reach = sonar.mount_radius + 0.3
    i, j = planner._cell(memory, reach * math.cos(angle),
                         reach * math.sin(angle))
    assert memory.grid[i, j] == vfh.INCREMENT
    assert memory.grid.sum() == vfh.INCREMENT


def _standalone(kind, params=None):
    planner = make_planner(kind, params=params or PlannerParams())
    simulator = Simulator(planner)
    context = simulator.get_mutable_context()
    return planner, simulator, context


@pytest.mark.parametrize("kind", NAMES)
def test_periodic_update_at_dt(kind):
    """The reference changes at t = 0, dt, 2 dt, ... and not between."""
    planner, simulator, context = _standalone(kind)
    d_e = planner.sonar.max_range
    planner.get_pose_input_port().FixValue(context, [0.0, 0.0, 0.0])
    planner.get_ranges_input_port().FixValue(context, [d_e] * 8)
    planner.get_goal_input_port().FixValue(context, [3.0, 0.0])
    simulator.AdvanceTo(0.0)
    first = planner.get_reference_output_port().Eval(context).copy()
    assert first[0] > 0.0 and abs(first[1]) < 1e-12
    planner.get_pose_input_port().FixValue(context, [0.5, 0.0, 0.0])
    simulator.AdvanceTo(0.5 * planner.params.dt)
    np.testing.assert_array_equal(
        planner.get_reference_output_port().Eval(context), first)
    # Drake handles the events of time t at the start of the step after t.
    simulator.AdvanceTo(1.5 * planner.params.dt)
    moved = planner.get_reference_output_port().Eval(context)
    assert moved[0] > 0.5
    mode = planner.get_mode_output_port().Eval(context)[0]
    assert Mode(int(mode)) == Mode.MOTION_TRACKING


@pytest.mark.parametrize("kind", NAMES)
def test_state_lives_in_the_context(kind):
    """Two contexts of one system, stepped in turn, each give what it gives
    alone: nothing per-run is kept on the system."""
    planner = make_planner(kind)
    d_e = planner.sonar.max_range

    def run(contexts_inputs, interleave):
        sims = []
        for pose, ranges in contexts_inputs:
            sim = Simulator(planner)
            c = sim.get_mutable_context()
            planner.get_pose_input_port().FixValue(c, pose)
            planner.get_ranges_input_port().FixValue(c, ranges)
            planner.get_goal_input_port().FixValue(c, [2.0, 2.0])
            sims.append(sim)
        outs = [[] for _ in sims]
        steps = [k * planner.params.dt for k in range(1, 30)]
        order = ([(t, i) for t in steps for i in range(len(sims))]
                 if interleave else
                 [(t, i) for i in range(len(sims)) for t in steps])
        for t, i in order:
            sims[i].AdvanceTo(t)
            c = sims[i].get_context()
            outs[i].append(np.concatenate((
                planner.get_reference_output_port().Eval(c),
                planner.get_mode_output_port().Eval(c))))
        return outs

    a = ([0.0, 0.0, 0.0], [d_e, d_e, d_e, 0.2, 0.2, d_e, d_e, d_e])
    b = ([1.0, 0.0, 1.0], [0.1] + [d_e] * 7)
    np.testing.assert_array_equal(run([a, b], True), run([a, b], False))


@pytest.mark.parametrize("kind", NAMES)
def test_a_cloned_context_shares_no_memory_that_changes(kind):
    """The Context holds the memory without copying it (copies of it are
    the same object: planners/_base.py), which is safe because a step
    replaces the memory and never changes the one it was given: stepping
    a clone leaves the original's memory as it was."""
    planner = make_planner(kind)
    d_e = planner.sonar.max_range
    context = planner.CreateDefaultContext()
    planner.get_pose_input_port().FixValue(context, [0.0, 0.0, 0.0])
    planner.get_ranges_input_port().FixValue(
        context, [d_e, d_e, d_e, 0.3, 0.3, d_e, d_e, d_e])
    planner.get_goal_input_port().FixValue(context, [3.0, 0.5])
    planner.ExecuteForcedEvents(context)
    kept = planner.memory(context)
    before = {f.name: getattr(kept, f.name)
              for f in dataclasses.fields(kept)}
    clone = context.Clone()
    for k in range(5):
        planner.get_pose_input_port().FixValue(clone, [0.05 * k, 0.0, 0.1])
        planner.get_ranges_input_port().FixValue(clone, [0.2 + 0.05 * k] * 8)
        planner.ExecuteForcedEvents(clone)
    assert planner.memory(clone) is not kept
    assert planner.memory(context) is kept
    assert {f.name: getattr(kept, f.name)
            for f in dataclasses.fields(kept)} == before


@pytest.mark.parametrize("kind", NAMES)
def test_free_space_run_reaches_the_goal(kind):
    scenario = da.Scenario(name=f"free_{kind}", goal=[2.0, 1.0],
                           starts=[[0.0, 0.0, 0.3]], t_max=200.0,
                           planner_kind=kind)
    result = da.simulate(scenario)
    assert result.outcome == "reached", result.reason
    assert result.path_length < 1.1 * np.hypot(2.0, 1.0)
    assert type(da.loop.diagram.robot_system(da.build_diagram(scenario),
                                             "planner")) is planner_class(kind)


@pytest.mark.parametrize("kind", NAMES)
def test_bad_pose_stops_the_run(kind):
    from drake_adaptive.planners._base import BAD_INPUT_PREFIX
    planner, simulator, context = _standalone(kind)
    planner.get_pose_input_port().FixValue(context, [np.nan, 0.0, 0.0])
    planner.get_ranges_input_port().FixValue(context, [0.65] * 8)
    planner.get_goal_input_port().FixValue(context, [1.0, 0.0])
    simulator.Initialize()
    status = simulator.AdvanceTo(1.0)
    assert status.message().startswith(BAD_INPUT_PREFIX)


def test_extended_with_every_switch_off_is_the_paper(paper_scenario_path):
    scenario = da.load_scenario(paper_scenario_path("fig7_four_squares"))
    paper = da.simulate(scenario, 2)
    off = dataclasses.replace(scenario, planner_kind="extended",
                              planner=dataclasses.replace(
                                  scenario.planner, hit_memory=False,
                                  tangent_leave=False, adaptive_d_s=False,
                                  goal_side=False, reverse_after=0.0,
                                  echo_map=False, speed_rule=False))
    extended = da.simulate(off, 2)
    assert paper.outcome == extended.outcome == "reached"
    np.testing.assert_array_equal(paper.poses, extended.poses)
    np.testing.assert_array_equal(paper.modes, extended.modes)


def test_planner_kind_is_validated():
    scenario = da.Scenario(name="x", goal=[1.0, 0.0],
                           starts=[[0.0, 0.0, 0.0]], planner_kind="nope")
    with pytest.raises(ScenarioValidationError, match="planner_kind"):
        validate_scenario(scenario)
    validate_scenario(dataclasses.replace(scenario, planner_kind="bug2"))


def test_planner_kind_from_yaml(tmp_path):
    path = tmp_path / "w.yaml"
    path.write_text("name: w\ngoal: [1.0, 0.0]\nstarts: [[0.0, 0.0, 0.0]]\n"
                    "planner_kind: tangent-bug\n")
    assert da.load_scenario(path).planner_kind == "tangent-bug"
    path.write_text("name: w\ngoal: [1.0, 0.0]\nstarts: [[0.0, 0.0, 0.0]]\n"
                    "planner_kind: dwa\n")
    with pytest.raises(ScenarioValidationError, match="planner_kind"):
        da.load_scenario(path)


def test_add_adaptive_robot_kind():
    from pydrake.systems.framework import DiagramBuilder
    builder = DiagramBuilder()
    robot = da.add_adaptive_robot(builder, name="r", start=[0.0, 0.0, 0.0],
                                  goal=[1.0, 0.0], kind="vfh")
    assert type(robot.planner) is planner_class("vfh")
    builder.Build()


def test_cli_planners_and_simulate_planner(tmp_path, capsys):
    from drake_adaptive.cli import main
    assert main(["planners", "--names-only"]) == 0
    assert capsys.readouterr().out.split() == NAMES
    path = tmp_path / "free.yaml"
    path.write_text("name: free\ngoal: [0.5, 0.0]\n"
                    "starts: [[0.0, 0.0, 0.0]]\n")
    assert main(["simulate", "--quiet", "--json", "--planner", "bug2",
                 str(path)]) == 0
    assert '"outcome": "reached"' in capsys.readouterr().out
    assert main(["simulate", "--planner", "nope", str(path)]) == 2
    assert "nope" in capsys.readouterr().err


@pytest.mark.parametrize("kind", NAMES)
def test_forced_events_step_the_planner_alone(kind):
    """A user unit-tests any planner without a Simulator: fix the inputs,
    execute the forced events, read the outputs."""
    planner = make_planner(kind, params=PlannerParams())
    context = planner.CreateDefaultContext()
    planner.get_pose_input_port().FixValue(context, [0.0, 0.0, 0.0])
    planner.get_ranges_input_port().FixValue(context, [0.65] * 8)
    planner.get_goal_input_port().FixValue(context, [3.0, 0.0])
    before = planner.get_reference_output_port().Eval(context).copy()
    planner.ExecuteForcedEvents(context)
    after = planner.get_reference_output_port().Eval(context)
    assert not np.allclose(before, after)
    # Free space, object ahead: one step d_n towards it; extended, from
    # rest, the speed one period of braking acceleration gives (a·dt, its
    # speed rule), for one period.
    dt = PlannerParams().dt
    step = EXTENDED_A_MAX * dt * dt if kind == "extended" else (
        PlannerParams().d_n)
    np.testing.assert_allclose(after, [step, 0.0], atol=1e-9)
    assert planner.get_mode_output_port().Eval(context)[0] == (
        Mode.MOTION_TRACKING)


@pytest.mark.parametrize("kind", NAMES)
def test_parameters_are_copied_at_construction(kind):
    params = PlannerParams()
    planner = make_planner(kind, params=params)
    params.d_n = 0.1
    planner.params.d_n = 0.2
    assert planner.params.d_n == PlannerParams().d_n
    with pytest.raises(ValueError, match="d_n"):
        make_planner(kind, params=PlannerParams(d_n=-1.0))


@pytest.mark.parametrize("kind", NAMES)
def test_a_goal_moved_after_arriving_is_reached_too(kind):
    """The goal port may change: after the first goal is reached, a second
    one (fed through the same port) is reached as well."""
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import LogVectorOutput
    from pydrake.trajectories import PiecewisePolynomial
    from pydrake.systems.primitives import TrajectorySource
    builder = DiagramBuilder()
    robot = da.add_adaptive_robot(builder, name="r", start=[0.0, 0.0, 0.0],
                                  kind=kind)
    # Goal (1, 0) until t = 60 s, then (1, 1).
    goals = PiecewisePolynomial.ZeroOrderHold(
        [0.0, 60.0, 1e4], np.array([[1.0, 1.0, 1.0], [0.0, 1.0, 1.0]]))
    source = builder.AddSystem(TrajectorySource(goals))
    builder.Connect(source.get_output_port(), robot.goal)
    log = LogVectorOutput(robot.pose, builder, publish_period=0.1)
    modes = LogVectorOutput(robot.mode, builder, publish_period=0.1)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(150.0)
    context = simulator.get_context()
    times = log.FindLog(context).sample_times()
    poses = log.FindLog(context).data().T
    reached = modes.FindLog(context).data()[0] == int(Mode.GOAL_REACHED)
    first = reached & (times < 60.0)
    assert first.any(), "the first goal was not reached before t = 60 s"
    assert np.hypot(*(poses[first][0, :2] - [1.0, 0.0])) <= 0.05
    assert reached[-1], "the moved goal was not reached"
    assert np.hypot(*(poses[-1, :2] - [1.0, 1.0])) <= 0.05


@pytest.mark.parametrize("kind", NAMES)
def test_goal_reached_latches_until_the_goal_moves(kind):
    """The shell's latch: once d_ro is within the goal tolerance the mode
    stays GOAL_REACHED with the reference at the robot, even when the pose
    then reads farther off and an obstacle is seen ahead; a goal moved
    farther than goal_change_tolerance releases it."""
    planner = make_planner(kind)
    context = planner.CreateDefaultContext()
    tolerance = planner.params.goal_tolerance

    def step(pose, goal, ranges):
        planner.get_pose_input_port().FixValue(context, pose)
        planner.get_goal_input_port().FixValue(context, goal)
        planner.get_ranges_input_port().FixValue(context, ranges)
        planner.ExecuteForcedEvents(context)
        return (Mode(int(planner.get_mode_output_port().Eval(context)[0])),
                planner.get_reference_output_port().Eval(context).tolist())

    d_e = planner.sonar.max_range
    clear, wall = [d_e] * 8, [d_e, d_e, d_e, 0.1, 0.1, d_e, d_e, d_e]
    assert step([0.0, 0.0, 0.0], [2.0, 0.0], clear)[0] == (
        Mode.MOTION_TRACKING)
    assert step([2.0 - 0.5 * tolerance, 0.0, 0.0], [2.0, 0.0], clear) == (
        Mode.GOAL_REACHED, [2.0 - 0.5 * tolerance, 0.0])
    assert step([1.5, 0.2, 0.0], [2.0, 0.0], wall) == (
        Mode.GOAL_REACHED, [1.5, 0.2])
    assert step([1.5, 0.2, 0.0], [2.0, 2.0], clear)[0] != Mode.GOAL_REACHED


@pytest.mark.parametrize("kind", NAMES)
def test_the_step_sees_the_ranges_cleaned(kind):
    """The shell cleans the readings once for every planner: a step gets
    NaN as no echo (d_e), negatives as 0, and nothing beyond d_e."""
    seen = []

    class Recording(planner_class(kind)):
        def step(self, memory, pose, ranges, goal):
            seen.append(list(ranges))
            return super().step(memory, pose, ranges, goal)

    planner = Recording()
    d_e = planner.sonar.max_range
    context = planner.CreateDefaultContext()
    planner.get_pose_input_port().FixValue(context, [0.0, 0.0, 0.0])
    planner.get_goal_input_port().FixValue(context, [2.0, 0.0])
    planner.get_ranges_input_port().FixValue(
        context, [np.nan, -1.0, np.inf, 9.0, -np.inf, 0.3, np.nan, d_e])
    planner.ExecuteForcedEvents(context)
    assert seen == [[d_e, 0.0, d_e, d_e, 0.0, 0.3, d_e, d_e]]


def test_the_leave_needs_room_beside_the_free_line_on_a_dense_ring():
    """TangentBug's leave test (extended's ``tangent_view``): the beams
    beside the one that holds the object must show no echo within d_s.
    On the laser that is the beams within 20° of it, not the two next to
    it (0.375° away); on the paper's ring the two next to it."""
    from drake_adaptive.planners.extended import NEIGHBOUR_DEG, tangent_view
    params = PlannerParams()
    pose, goal = (0.0, 0.0, 0.0), (3.0, 0.0)
    # The object dead ahead: the laser's beam at -0.1875° holds it, the
    # paper ring's s4 (-10°); an echo 10° off on the laser, at s3 (-30°)
    # on the paper's ring.
    for sonar, side_deg in ((_ring("laser270"), 0.5 * NEIGHBOUR_DEG),
                            (SonarParams(), -30.0)):
        ranges = [sonar.max_range] * len(sonar.angles_deg)
        assert tangent_view(pose, ranges, goal, params, sonar)[0] is True
        # An echo within d_s some way off the object's line.
        side = min(range(len(ranges)), key=lambda i: abs(
            sonar.angles_deg[i] - side_deg))
        ranges[side] = 0.5 * params.d_s
        assert tangent_view(pose, ranges, goal, params, sonar)[0] is False
        # Farther off than the neighbours: the way is free.
        ranges[side] = sonar.max_range
        far = min(range(len(ranges)), key=lambda i: abs(
            sonar.angles_deg[i] - 70.0))
        ranges[far] = 0.5 * params.d_s
        assert tangent_view(pose, ranges, goal, params, sonar)[0] is True
    # The paper ring's s1 (-90°) and s2 (-50°) are neighbours 40° apart.
    paper = SonarParams()
    ranges = [paper.max_range] * 8
    ranges[1] = 0.5 * params.d_s
    assert tangent_view(pose, ranges, (0.0, 3.0), params, paper)[0] is False


def test_a_rear_echo_is_no_gap_beside_the_robot_and_not_gone_round():
    """extended on ring16: the gap beside the robot (adaptive d_s) and the
    echo a path goes round are read within the paper's ±90° span; an echo
    of the rear array alone changes neither."""
    from drake_adaptive.planners.extended import (
        gap_safety_distance, path_side)
    params = PlannerParams()
    sonar = SonarParams().with_ring("ring16")
    ranges = [sonar.max_range] * 16
    # Left rear (s15, -150°) and right rear (s10, 130°) see walls close by.
    ranges[13], ranges[9] = 0.05, 0.05
    assert gap_safety_distance(ranges, params, sonar) == params.d_s
    assert path_side((0.0, 0.0, 0.0), ranges, (2.0, 1.0), sonar) is None
    # The same walls beside the body (s1, s8 at ±90°) make a gap.
    ranges[0], ranges[7] = 0.05, 0.05
    assert gap_safety_distance(ranges, params, sonar) == params.d_s_min
    ranges = [sonar.max_range] * 16
    ranges[13], ranges[2] = 0.05, 0.3  # rear nearer, s3 (-30°) ahead-left
    assert path_side((0.0, 0.0, 0.0), ranges, (2.0, -1.0), sonar) is not None
