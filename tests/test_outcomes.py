"""Every run ends with an honest outcome, with the time and place it was
decided: reached, collision, timeout, stuck (loop or spin), fault."""

import math

import numpy as np
import pytest
from pydrake.systems.framework import LeafSystem

from drake_adaptive.runs import diagram as diagram_module
from drake_adaptive.worlds.geometry import Box, Circle
from drake_adaptive.mode import Mode
from drake_adaptive.params import SonarParams
from drake_adaptive.worlds.scenario import Scenario, load_scenario
from drake_adaptive.runs.simulate import OUTCOMES, StuckRule, _Judge, simulate


def _where_matches(result):
    """The reason's place is the robot's (true) place at the end."""
    u, v = result.end_pose[:2]
    assert f"({u:.3f}, {v:.3f})" in result.reason
    assert f"t = {result.sim_time:.1f} s" in result.reason


def test_reached(paper_scenario_path):
    result = simulate(load_scenario(paper_scenario_path("fig8_u_shapes")))
    assert result.outcome == "reached"
    assert math.hypot(result.end_pose[0] - 3.0, result.end_pose[1] - 5.5) \
        <= 0.05 + 1e-9
    _where_matches(result)


def test_collision_with_an_obstacle_the_sonars_cannot_see():
    # One ray per sonar leaves a 20° gap dead ahead: a thin post there is
    # never seen, and the robot drives into it.
    scenario = Scenario(
        name="post", goal=[3.0, 0.0], starts=[[0.0, 0.0, 0.0]],
        obstacles=[Circle(center=[1.5, 0.0], radius=0.01)], t_max=200.0,
        sonar=SonarParams(beam_width_deg=0.0))
    result = simulate(scenario)
    assert result.outcome == "collision"
    assert result.min_clearance < 0.0
    # Judged at the first sample inside: one step earlier it was clear.
    assert 1.5 - 0.01 - 0.2 - 0.005 < result.end_pose[0] <= 1.5 - 0.2
    _where_matches(result)


def test_timeout(paper_scenario_path):
    result = simulate(load_scenario(paper_scenario_path("fig8_u_shapes")),
                      t_max=20.0)
    assert result.outcome == "timeout"
    assert result.sim_time == pytest.approx(20.0, abs=0.11)
    assert "t_max = 20 s" in result.reason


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


def test_fault_when_the_pose_goes_nan(paper_scenario_path, monkeypatch):
    monkeypatch.setattr(diagram_module, "OdometryDrift", _PoseGoesNaN)
    scenario = load_scenario(paper_scenario_path("fig8_u_shapes"))
    scenario.noise.drift_distance = 0.01  # Puts the stand-in in the loop.
    result = simulate(scenario)
    assert result.outcome == "fault"
    assert "pose input is not finite" in result.reason
    assert result.sim_time == pytest.approx(5.0, abs=1e-6)
    assert np.isfinite(result.poses).all()
    assert np.isfinite(result.wheel_velocities).all()


# --- The stuck rules on synthetic logs -----------------------------------

class _Log:
    def __init__(self, times, data):
        self._times, self._data = times, data

    def sample_times(self):
        return self._times

    def data(self):
        return self._data


class _Sink:
    def __init__(self, log):
        self._log = log

    def FindLog(self, context):
        return self._log


class _Diagram:
    def __init__(self, times, poses, modes):
        self._systems = {
            "pose_log": _Sink(_Log(times, poses.T.copy())),
            "mode_log": _Sink(_Log(times, modes[None, :].astype(float))),
            "plant": None}

    def GetSubsystemByName(self, name):
        return self._systems[name]


def _judge(times, poses, modes, goal=(10.0, 0.0)):
    scenario = Scenario(goal=list(goal), starts=[[0.0, 0.0, 0.0]])
    judge = _Judge(_Diagram(times, poses, modes), scenario, StuckRule())
    # Judged in chunks as the monitor would.
    for _ in range(0, len(times), 50):
        if judge.check(None):
            break
    return judge


def test_spin_of_more_than_one_turn_is_stuck():
    times = np.arange(1, 601) * 0.1
    omega = 0.24  # v_c / b
    poses = np.column_stack((np.ones_like(times), np.ones_like(times),
                             omega * times))
    judge = _judge(times, poses, np.full(len(times), int(
        Mode.SELF_ROTATION_CW)))
    assert judge.outcome == "stuck" and "spinning" in judge.reason
    expected = (2 * math.pi + math.radians(30.0)) / omega
    assert judge.end_time == pytest.approx(expected, abs=0.25)


def test_one_turn_then_leaving_is_not_stuck():
    omega, speed = 0.24, 0.04
    turn = 2 * math.pi / omega
    times = np.arange(1, 3001) * 0.1
    theta = np.minimum(omega * times, 2 * math.pi)
    moving = np.maximum(times - turn, 0.0)
    poses = np.column_stack((1.0 + speed * moving, np.ones_like(times),
                             theta))
    modes = np.where(times <= turn, int(Mode.SELF_ROTATION_CW),
                     int(Mode.MOTION_TRACKING))
    assert _judge(times, poses, modes).outcome is None


def test_circling_the_same_loop_is_stuck():
    radius, speed = 0.6, 0.04
    lap = 2 * math.pi * radius / speed
    times = np.arange(1, 4001) * 0.1
    phase = speed * times / radius
    poses = np.column_stack((radius * np.cos(phase), radius * np.sin(phase),
                             phase + math.pi / 2))
    judge = _judge(times, poses, np.full(len(times), int(
        Mode.OBSTACLE_AVOIDANCE)))
    assert judge.outcome == "stuck" and "going round a loop" in judge.reason
    # The start is the closest point: decided after one lap, less the
    # loop_distance (3 cm) of arc.
    assert lap - 0.03 / speed - 0.6 < judge.end_time < lap + 0.6


def test_circles_that_move_on_are_not_a_loop():
    radius, speed, drift = 0.6, 0.04, 0.004
    times = np.arange(1, 4001) * 0.1
    phase = speed * times / radius
    poses = np.column_stack((radius * np.cos(phase) + drift * times,
                             radius * np.sin(phase), phase + math.pi / 2))
    judge = _judge(times, poses, np.full(len(times), int(
        Mode.OBSTACLE_AVOIDANCE)), goal=(100.0, 0.0))
    assert judge.outcome is None


def test_standing_still_is_stuck():
    times = np.arange(1, 1001) * 0.1
    poses = np.tile([1.0, 1.0, 0.3], (len(times), 1))
    judge = _judge(times, poses, np.full(len(times), int(
        Mode.MOTION_TRACKING)))
    assert judge.outcome == "stuck"
    assert judge.end_time == pytest.approx(StuckRule().loop_after, abs=0.6)


def test_outcomes_are_the_documented_ones():
    assert OUTCOMES == ("reached", "collision", "timeout", "stuck", "fault")
