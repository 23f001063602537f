"""``extended`` paced by its robot (issue 16): the stopping rule, the
plant's wheel acceleration limit, lengths in body radii, and the rules of
issue 19 that no test guarded (forgetting time scale, leave margin, leave
safety clause)."""

import dataclasses
import math

import numpy as np
import pytest
from pydrake.autodiffutils import AutoDiffXd
from pydrake.symbolic import Expression

import drake_adaptive as da
from drake_adaptive.mode import Mode
from drake_adaptive.params import (
    EXTENDED_A_MAX, PlannerParams, RobotParams, SonarParams)
from drake_adaptive.loop.robots import controller_planner, robot_for
from drake_adaptive.planners.extended import (
    ExtendedMemory, ExtendedPlanner, free_distance, paced_step,
    rotation_speed, stopping_speed)
from drake_adaptive.systems.controller import tracking_errors
from drake_adaptive.systems.plant import (
    APPLIED, DifferentialDrivePlant, DifferentialDrivePlant_)

D_E = 0.65
FREE = [D_E] * 8
OFF = dict(hit_memory=False, tangent_leave=False, adaptive_d_s=False,
           goal_side=False, echo_map=False, reverse_after=0.0)


# --- The plant's acceleration limit ----------------------------------------

def _applied_after(plant, context, command, ticks):
    plant.get_wheel_velocities_input_port().FixValue(context, command)
    out = []
    for _ in range(ticks):
        update = plant.EvalUniquePeriodicDiscreteUpdate(context)
        context.SetDiscreteState(update.get_vector(0).CopyToVector())
        out.append(context.get_discrete_state_vector().CopyToVector()[
            APPLIED].copy())
    return np.array(out)


def test_a_max_limits_each_wheel_change_per_period_and_is_off_by_default():
    fast = DifferentialDrivePlant(robot=RobotParams())
    applied = _applied_after(fast, fast.CreateDefaultContext(),
                             [0.4, -0.4], 2)
    np.testing.assert_allclose(applied[0], [0.4, -0.4])  # at once
    limited = DifferentialDrivePlant(robot=RobotParams(a_max=1.0))
    applied = _applied_after(limited, limited.CreateDefaultContext(),
                             [0.4, -0.4], 5)
    np.testing.assert_allclose(applied[:, 0], [0.1, 0.2, 0.3, 0.4, 0.4])
    np.testing.assert_allclose(applied[:, 1], [-0.1, -0.2, -0.3, -0.4, -0.4])
    # Still clipped to v_max.
    applied = _applied_after(limited, limited.CreateDefaultContext(),
                             [2.0, 0.0], 6)
    assert applied[:, 0].max() == pytest.approx(0.4)


def test_the_drive_keeps_every_bound():
    plant = DifferentialDrivePlant(robot=RobotParams(a_max=1.0))
    context = plant.CreateDefaultContext()
    rng = np.random.default_rng(0)
    last = np.zeros(2)
    for _ in range(200):
        now = _applied_after(plant, context, rng.uniform(-1.0, 1.0, 2), 1)[0]
        assert np.all(np.abs(now - last) <= 0.1 + 1e-12)
        assert np.all(np.abs(now) <= 0.4 + 1e-12)
        last = now


@pytest.mark.parametrize("convert", ["ToAutoDiffXd", "ToSymbolic"])
def test_a_max_survives_scalar_conversion(convert):
    plant = DifferentialDrivePlant(robot=RobotParams(a_max=1.0))
    other = getattr(plant, convert)()
    context = other.CreateDefaultContext()
    other.get_wheel_velocities_input_port().FixValue(
        context, np.array([0.4, -0.4], dtype=object) if convert ==
        "ToSymbolic" else [AutoDiffXd(0.4), AutoDiffXd(-0.4)])
    update = other.EvalUniquePeriodicDiscreteUpdate(context)
    applied = update.get_vector(0).CopyToVector()[APPLIED]
    values = [float(x.Evaluate()) if isinstance(x, Expression)
              else x.value() for x in applied]
    assert values == pytest.approx([0.1, -0.1])
    assert isinstance(other, DifferentialDrivePlant_[
        Expression if convert == "ToSymbolic" else AutoDiffXd])


def test_an_extended_robot_gets_a_motor_limit_the_paper_robot_does_not():
    p = PlannerParams()
    assert robot_for("paper", RobotParams(), p).a_max == 0.0
    assert robot_for("extended", RobotParams(), p).a_max == EXTENDED_A_MAX
    assert robot_for("extended", RobotParams(a_max=2.0), p).a_max == 2.0
    off = PlannerParams(speed_rule=False)
    assert robot_for("extended", RobotParams(), off).a_max == 0.0


# --- The stopping rule -----------------------------------------------------

def test_stopping_speed_stops_within_the_room():
    for room in (0.05, 0.12, 0.6, 2.0):
        v = stopping_speed(room, 1.0, 0.1)
        assert v * 0.1 + v * v / 2.0 == pytest.approx(room)
    assert stopping_speed(0.0, 1.0, 0.1) == 0.0
    # The defaults: d_e - d_s_min = 0.6 m of room allow 1 m/s.
    assert stopping_speed(D_E - PlannerParams().d_s_min, 1.0, 0.1) == (
        pytest.approx(1.0))


def test_free_distance_is_the_body_corridor_up_to_what_was_seen():
    s = SonarParams()
    pose = (0.0, 0.0, 0.0)
    assert free_distance(pose, FREE, 0.0, s, 0.2) == D_E
    # Straight behind: no cone holds it, nothing there was seen.
    assert free_distance(pose, FREE, math.pi, s, 0.2) == 0.0
    # An echo 0.3 m from the front pair: the body stops short of it.
    ahead = [D_E] * 3 + [0.3, 0.3] + [D_E] * 3
    assert free_distance(pose, ahead, 0.0, s, 0.2) < 0.31
    # A wall beside (s1 at 0.1 m, 0.3 m from P) is not in the corridor.
    assert free_distance(pose, [0.1] + [D_E] * 7, 0.0, s, 0.2) == D_E


def _pace(ranges, last_speed=0.0, v_max=0.4, moving=0.0, goal=(10.0, 0.0),
          reference=(1.0, 0.0), mode=Mode.MOTION_TRACKING, body=0.2):
    return paced_step((0.0, 0.0, 0.0), ranges, goal, mode, reference,
                      last_speed=last_speed, moving=moving, v_max=v_max,
                      brake=1.0, dt=0.1, margin=0.05, body=body,
                      sonar=SonarParams())


def test_paced_step_ramps_to_v_max_and_brakes_for_what_is_ahead():
    speed, ref = _pace(FREE)
    assert speed == pytest.approx(0.1) and ref[0] == pytest.approx(0.01)
    speed, ref = _pace(FREE, last_speed=0.4)
    assert speed == pytest.approx(0.4) and ref == pytest.approx((0.04, 0.0))
    # What half of d_e less d_s_min allows (the echo may come as fast),
    # less the period's travel held in reserve.
    speed, _ = _pace(FREE, last_speed=2.0, v_max=5.0)
    assert speed == pytest.approx(stopping_speed(0.3 - 0.2, 1.0, 0.1))
    ahead = [D_E] * 3 + [0.2, 0.2] + [D_E] * 3
    speed, _ = _pace(ahead, last_speed=1.0, v_max=1.0)
    room = free_distance((0.0, 0.0, 0.0), ahead, 0.0, SonarParams(), 0.2)
    assert speed == pytest.approx(stopping_speed(
        0.5 * (room - 0.05) - 0.1, 1.0, 0.1))
    assert speed < 0.5
    # Near the object it brakes for it, and never steps past it.
    speed, ref = _pace(FREE, last_speed=0.4, goal=(0.02, 0.0))
    assert ref[0] <= 0.02 + 1e-12 and speed < 0.2
    # Self-rotation is not paced.
    assert _pace(FREE, mode=Mode.SELF_ROTATION_CW, reference=(0.0, 0.0)) == (
        (0.0, (0.0, 0.0)))


def test_the_controller_drives_a_turning_step_at_the_speed_asked():
    """The controller's forward speed is kp·e_x (kp = 1/dt), e_x the
    step's part along the heading: a step off the heading is lengthened
    by 1/cos of its bearing, so that the speed is cos(turn) of the rule's
    once, not twice."""
    turn = math.radians(20.0)
    reference = (math.cos(turn), math.sin(turn))
    speed, ref = _pace(FREE, last_speed=0.4, moving=0.4, reference=reference)
    assert speed == pytest.approx(0.4 * math.cos(turn))
    e_x, alpha = tracking_errors((0.0, 0.0, 0.0), ref)
    assert alpha == pytest.approx(turn)
    assert e_x / 0.1 == pytest.approx(speed)


def test_a_sharp_turn_at_speed_waits_for_braking_straight():
    left = (0.0, 1.0)  # 90° off the heading
    speed, ref = _pace(FREE, last_speed=0.4, moving=0.4, reference=left)
    assert speed == 0.0 and abs(ref[1]) < 1e-9 and ref[0] > 0.0
    speed, ref = _pace(FREE, last_speed=0.0, moving=0.0, reference=left)
    assert ref[1] > 0.0  # slow: it turns


def test_the_sweep_reaches_as_far_as_the_turn_rate_carries_the_heading():
    """An echo 0.06 m off s8 (straight right) is not in the way ahead, but
    a robot turning right at 1.5 rad/s while it stops from 0.4 m/s
    (0.5 s) sweeps 43° right, where it is: it brakes. Turning left, the
    fan leads away from it: full speed. Caught the mutants: the sweep
    left out (turning ignored: 0.4 m/s in both) and its sign flipped
    (the right turn at 0.4 m/s, the left one braked)."""
    right = [D_E] * 7 + [0.06]
    kw = dict(last_speed=0.4, moving=0.4, v_max=0.4, brake=1.0, dt=0.1,
              margin=0.05, body=0.2, sonar=SonarParams())
    pose, goal = (0.0, 0.0, 0.0), (10.0, 0.0)
    ahead = (1.0, 0.0)
    steady, _ = paced_step(pose, right, goal, Mode.MOTION_TRACKING, ahead,
                           turning=0.0, **kw)
    assert steady == pytest.approx(0.4)
    braking, _ = paced_step(pose, right, goal, Mode.MOTION_TRACKING, ahead,
                            turning=-1.5, **kw)
    assert braking == 0.0
    away, _ = paced_step(pose, right, goal, Mode.MOTION_TRACKING, ahead,
                         turning=1.5, **kw)
    assert away == pytest.approx(0.4)


def test_the_planner_reads_its_turn_rate_from_the_last_pose():
    """ExtendedPlanner keeps the last heading and passes the measured turn
    rate on: the same echo and heading, a last pose 8.6° left of this one
    (turning right at 1.5 rad/s), gives a slower step than a last pose on
    this heading."""
    planner = ExtendedPlanner(params=PlannerParams(**OFF))
    right = [D_E] * 7 + [0.06]
    pose = [0.0, 0.0, 0.0]
    speeds = []
    for last_theta in (0.0, 0.15):
        memory = ExtendedMemory(speed=0.4, last_pose=(-0.04, 0.0,
                                                      last_theta))
        memory, _, _ = planner.step(memory, pose, right, [10.0, 0.0])
        assert len(memory.last_pose) == 3
        speeds.append(memory.speed)
    assert speeds[1] < speeds[0]


def test_cruise_speed_is_the_robots_v_max():
    """``--set robot.v_max=1.0`` alone makes a faster robot."""
    for v_max in (0.4, 1.0):
        planner = ExtendedPlanner(params=PlannerParams(**OFF),
                                  robot=RobotParams(v_max=v_max))
        memory, pose = ExtendedMemory(), [0.0, 0.0, 0.0]
        for _ in range(20):
            memory, mode, ref = planner.step(memory, pose, FREE, [50.0, 0.0])
            assert mode == Mode.MOTION_TRACKING
            pose = [ref[0], 0.0, 0.0]
        # 0.4 m/s, or at 1 m/s the speed that stops within half of d_e
        # less d_s_min, less a period's travel: v·dt + v²/2a = 0.3 - v·dt.
        cruise = min(v_max, 1.0 * (-0.2 + math.sqrt(0.04 + 0.6)))
        assert memory.speed == pytest.approx(cruise, abs=1e-3)
    # Off, the paper's d_n.
    off = ExtendedPlanner(params=PlannerParams(**OFF, speed_rule=False),
                          robot=RobotParams(v_max=1.0))
    _, _, ref = off.step(ExtendedMemory(), [0.0, 0.0, 0.0], FREE,
                         [50.0, 0.0])
    assert ref[0] == pytest.approx(PlannerParams().d_n)


# --- Lengths of the body ---------------------------------------------------

def _tour(planner, at):
    goal = (10.0, 0.0)
    front = [D_E, D_E, D_E, 0.2, 0.2, D_E, D_E, D_E]
    memory, _, _ = planner.step(ExtendedMemory(), [0.0, 0.0, 0.0], front,
                                list(goal))
    t_r = memory.paper.t_r
    side = [0.25] + [D_E] * 7 if t_r == 1 else [D_E] * 7 + [0.25]
    memory, _, _ = planner.step(memory, [0.0, 2.0, 0.0], side, list(goal))
    # Back beside the hit point (off the line, so that the paper's own
    # leave does not fire: d_ro is no new minimum).
    memory, _, _ = planner.step(memory, [0.0, at, 0.0], side, list(goal))
    return memory.paper.t_r != t_r


def test_the_hit_radius_is_a_length_of_the_body():
    p = PlannerParams(**dict(OFF, hit_memory=True))
    small = ExtendedPlanner(params=p, robot=RobotParams(body_radius=0.2))
    big = ExtendedPlanner(params=p, robot=RobotParams(body_radius=0.335))
    # 0.4 m from the hit point: within 1.5 R of the Jackal-sized body
    # (0.50 m), not of the paper's (0.30 m).
    assert not _tour(small, 0.4) and _tour(big, 0.4)
    assert _tour(small, 0.2)


# --- Rules of issue 19 -----------------------------------------------------

def test_forgetting_counts_seconds_not_steps():
    """A cell is forgotten ``forget_after`` seconds (not steps) after it was
    last seen. Caught the mutant ``forget_after / dt`` -> ``forget_after``."""
    p = PlannerParams(forget_after=3.0, speed_rule=False)
    planner = ExtendedPlanner(params=p)
    goal = [0.0, 5.0]
    pose = [0.0, 0.0, math.pi / 2]
    # One echo straight right (s8), then nothing more.
    right = [D_E] * 7 + [0.3]
    memory, _, _ = planner.step(ExtendedMemory(), pose, right, goal)
    assert len(memory.echoes) == 1
    # Then facing away (the echo behind, where no cone looks): a cone that
    # looked there and read nothing would erase it (CLEAR_WIDTH), which is
    # not forgetting.
    away = [0.0, 0.0, math.pi]
    seen = []
    for step in range(2, 60):
        memory, _, _ = planner.step(memory, away, FREE, goal)
        seen.append(len(memory.echoes))
    # Kept through 3 s (30 steps), gone at the first search after it.
    assert all(n == 1 for n in seen[:28])
    assert seen[-1] == 0


def _leave_setup(d_s_clause_echo=False):
    goal = (3.0, 0.0)
    front = [D_E, D_E, D_E, 0.2, 0.2, D_E, D_E, D_E]
    # At (0, 0.5), heading +u: the object 3.04 m away, 9.5° right (in
    # s5's cone), nothing in s4..s6; an echo on the right (s8) keeps the
    # robot beside the obstacle, and optionally one in s3 (30° left).
    later = [D_E] * 7 + [0.3]
    if d_s_clause_echo:
        later[2] = 0.5
    return goal, front, later


def _left(p, d_s_clause_echo=False):
    planner = ExtendedPlanner(params=p)
    goal, front, later = _leave_setup(d_s_clause_echo)
    memory, mode, _ = planner.step(ExtendedMemory(), [0.0, 0.0, 0.0], front,
                                   list(goal))
    assert mode == Mode.OBSTACLE_AVOIDANCE
    memory, mode, _ = planner.step(memory, [0.0, 0.5, 0.0], later,
                                   list(goal))
    return mode == Mode.MOTION_TRACKING and memory.hit is None


def test_tangent_leave_margin_and_its_safety_clause():
    """d_followed ≈ 2.6 m (the front echo), d_reach = 3.04 - 0.85 = 2.19 m:
    the leave needs d_reach below d_followed - 0.1 m (0.5 R). Caught the
    mutants: the leave margin × 10 (no leave) and the leave's safety
    clause removed (a leave with an echo in s3)."""
    p = PlannerParams(**dict(OFF, tangent_leave=True), speed_rule=False)
    assert _left(p)
    # 0.5 R is 0.1 m: with a margin of 3 R (0.6 m) d_reach misses it.
    assert not _left(dataclasses.replace(p, tangent_leave_margin=3.0))
    # An echo at the direct front (s3) forbids the leave.
    assert not _left(p, d_s_clause_echo=True)


# --- Faster sensing --------------------------------------------------------

@pytest.mark.parametrize("period", [0.05, 0.02])
def test_extended_reaches_at_a_faster_common_rate(paper_scenario_path,
                                                  period):
    scenario = da.load_scenario(paper_scenario_path("fig7_four_squares"))
    fast = dataclasses.replace(
        scenario, planner_kind="extended",
        planner=dataclasses.replace(scenario.planner, dt=period),
        sonar=dataclasses.replace(scenario.sonar, period=period),
        controller=dataclasses.replace(scenario.controller, period=period))
    result = da.simulate(fast, 0, t_max=200.0)
    assert result.outcome == "reached", result.reason
    assert result.min_clearance > 0.01


def test_extendeds_constants_are_checked_parameters():
    with pytest.raises(ValueError, match="planner.hit_radius"):
        ExtendedPlanner(params=PlannerParams(hit_radius=-1.0))
    with pytest.raises(ValueError, match="robot.a_max"):
        ExtendedPlanner(robot=RobotParams(a_max=-1.0))
    with pytest.raises(ValueError, match="robot.a_max"):
        DifferentialDrivePlant(robot=RobotParams(a_max=-1.0))


# --- Turning on the spot ---------------------------------------------------

def _run_on_after_a_spin(v_c, *, dt=0.1, a_max=1.0):
    """Heading change (rad) of a plant spinning at v_c from the tick the
    stopping reading is taken: one more period at v_c (the planner acts on
    it a period later), then a stop command until the wheels stand."""
    robot = RobotParams(a_max=a_max)
    plant = DifferentialDrivePlant(robot=robot, period=dt)
    context = plant.CreateDefaultContext()

    def tick(command):
        plant.get_wheel_velocities_input_port().FixValue(context, command)
        update = plant.EvalUniquePeriodicDiscreteUpdate(context)
        context.SetDiscreteState(update.get_vector(0).CopyToVector())
        return context.get_discrete_state_vector().CopyToVector()

    for _ in range(20):  # up to speed
        state = tick([v_c, -v_c])
    start = state[2]
    state = tick([v_c, -v_c])
    for _ in range(20):
        state = tick([0.0, 0.0])
    assert np.allclose(state[APPLIED], 0.0)
    return abs(state[2] - start)


def test_a_turn_on_the_spot_stops_within_half_a_cone():
    sonar, robot = SonarParams(), RobotParams()
    v_c = rotation_speed(robot=robot, sonar=sonar, dt=0.1, brake=1.0)
    half_cone = math.radians(sonar.beam_width_deg) / 2.0
    room = robot.half_axle * half_cone
    assert v_c * 0.1 + v_c * v_c / 2.0 == pytest.approx(room)
    assert v_c == pytest.approx(0.212, abs=1e-3)  # 5x the paper's 0.04
    assert _run_on_after_a_spin(v_c) <= half_cone
    # The wheel limit caps it: a slow robot turns at its v_max.
    assert rotation_speed(robot=RobotParams(v_max=0.1), sonar=sonar,
                          dt=0.1, brake=1.0) == 0.1
    # Spinning at the wheel limit instead runs on past the cone.
    assert _run_on_after_a_spin(robot.v_max) > half_cone


def test_only_an_extended_controller_turns_at_the_robots_rotation_speed(
        paper_scenario_path):
    scenario = da.load_scenario(paper_scenario_path("fig7_four_squares"))
    expected = rotation_speed(
        robot=robot_for("extended", scenario.robot, scenario.planner),
        sonar=scenario.sonar, dt=scenario.planner.dt, brake=EXTENDED_A_MAX)
    for kind, v_c in (("paper", scenario.planner.v_c),
                      ("extended", expected)):
        diagram = da.build_diagram(dataclasses.replace(
            scenario, planner_kind=kind))
        controller = da.loop.diagram.robot_system(diagram, "controller")
        v_r, v_l, _ = controller.command(Mode.SELF_ROTATION_CCW,
                                         (0.0, 0.0, 0.0), (0.0, 0.0),
                                         (0.0, 0.0))
        assert (v_r, v_l) == (v_c, -v_c), kind
    assert controller_planner("extended", dataclasses.replace(
        scenario.planner, speed_rule=False), robot=scenario.robot,
        sonar=scenario.sonar).v_c == scenario.planner.v_c
