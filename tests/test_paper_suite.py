"""The paper's seven runs end to end (section IV), and the CLI around them."""

import json
import subprocess
import sys

import numpy as np
import pytest

import drake_adaptive
from pydrake.systems.analysis import Simulator

from drake_adaptive import AdaptivePathPlanner, Mode, load_scenario, simulate

from conftest import PAPER, SCENARIOS

RUNS = [(name, k) for name in PAPER
        for k in range(len(load_scenario(SCENARIOS / f"{name}.yaml").starts))]


def test_the_paper_has_seven_runs():
    assert len(RUNS) == 3 + 2 + 1 + 1


@pytest.mark.parametrize("name, start", RUNS)
def test_paper_run_reaches_the_object_safely(name, start):
    scenario = load_scenario(SCENARIOS / f"{name}.yaml")
    result = simulate(scenario, start)
    assert result.outcome == "reached", result.reason
    assert result.min_clearance > 0.0
    # Reached on the truth: the last true pose is within the tolerance.
    end = result.poses[-1]
    miss = np.hypot(end[0] - scenario.goal[0], end[1] - scenario.goal[1])
    assert miss <= scenario.planner.goal_tolerance + 1e-9
    assert result.goal_miss == pytest.approx(miss, abs=1e-12)
    # The logs cover the run, one sample per planner period, and end at
    # the first sample in GOAL_REACHED.
    assert len(result.times) == len(result.poses) == len(result.modes)
    assert np.all(np.diff(result.times) == pytest.approx(0.1))
    assert result.ticks == len(result.times) - 1
    assert result.modes[-1] == Mode.GOAL_REACHED
    assert (result.modes[:-1] != Mode.GOAL_REACHED).all()
    # Every mode the paper describes is exercised on the way.
    assert Mode.OBSTACLE_AVOIDANCE in result.modes
    # The logged wheel speeds are the ones that moved the robot:
    # wheel_velocities[k + 1] drove poses[k] into poses[k + 1] (eq. 1).
    dt, b = scenario.planner.dt, scenario.robot.half_axle
    v_r, v_l = result.wheel_velocities[1:].T
    turn = np.diff(result.poses[:, 2])
    np.testing.assert_allclose(turn, dt * (v_r - v_l) / (2 * b), atol=1e-12)
    step = np.hypot(*np.diff(result.poses[:, :2], axis=0).T)
    np.testing.assert_allclose(step, dt * np.abs(v_r + v_l) / 2, atol=1e-5)


def test_the_planner_alone_replays_every_logged_mode():
    """The planner stepped alone, fed only the logged pose, ranges and goal
    of a paper run (no obstacle anywhere in its diagram), decides the very
    mode the closed loop logged at every tick: it reads nothing but its
    ports. ``modes[k + 1]`` is what the update at ``times[k]`` decided."""
    scenario = load_scenario(SCENARIOS / "fig8_u_shapes.yaml")
    result = simulate(scenario, 0)
    planner = AdaptivePathPlanner(params=scenario.planner,
                                  sonar=scenario.sonar)
    simulator = Simulator(planner)
    context = simulator.get_mutable_context()
    simulator.Initialize()
    replayed = []
    for k in range(len(result.times) - 1):
        planner.get_pose_input_port().FixValue(context, result.poses[k])
        planner.get_ranges_input_port().FixValue(context, result.ranges[k])
        planner.get_goal_input_port().FixValue(context, scenario.goal)
        # Past t_k, before t_k+1: the update at t_k has run, with these.
        simulator.AdvanceTo(result.times[k] + scenario.planner.dt / 2)
        replayed.append(int(planner.get_mode_output_port().Eval(context)[0]))
    assert len(set(replayed)) >= 4  # tracking, avoidance, rotation, reached
    np.testing.assert_array_equal(replayed, result.modes[1:])


def test_fig8_first_start_meets_the_obstacle_in_front_and_turns_right():
    # Section IV: from (3, 1) the robot tracks to "a", meets an obstacle at
    # the direct front, turns right in avoidance, then tracks from "b".
    scenario = load_scenario(SCENARIOS / "fig8_u_shapes.yaml")
    result = simulate(scenario, 0)
    modes = result.modes
    first_avoid = int(np.argmax(modes == Mode.OBSTACLE_AVOIDANCE))
    assert np.all(modes[:first_avoid] == Mode.MOTION_TRACKING)
    heading_before = result.poses[first_avoid, 2]
    heading_after = result.poses[first_avoid + 20, 2]
    assert heading_after < heading_before  # clockwise: a right turn
    assert modes[-2] == Mode.MOTION_TRACKING  # it finishes by tracking


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "drake_adaptive.cli",
                           *args], capture_output=True, text=True)


def test_cli_json_lines_have_the_documented_fields():
    done = _cli("simulate", str(SCENARIOS / "fig10_mixed_shapes.yaml"),
                "--start", "1", "--json", "--quiet")
    assert done.returncode == 0, done.stderr
    rows = [json.loads(line) for line in done.stdout.splitlines()]
    assert len(rows) == 1
    for key in ("scenario", "start_index", "start", "goal", "outcome",
                "reason", "sim_time", "path_length", "min_clearance",
                "goal_miss", "ticks", "wall_time", "end_pose"):
        assert key in rows[0]
    assert rows[0]["outcome"] == "reached"
    end, goal = rows[0]["end_pose"], rows[0]["goal"]
    assert rows[0]["goal_miss"] == pytest.approx(
        np.hypot(end[0] - goal[0], end[1] - goal[1]), abs=2e-6)
    assert rows[0]["goal_miss"] <= 0.05


def test_cli_exit_status_1_when_a_run_does_not_reach(tmp_path):
    scenario = tmp_path / "short.yaml"
    scenario.write_text((SCENARIOS / "fig10_mixed_shapes.yaml").read_text())
    done = _cli("simulate", str(scenario), "--t-max", "5", "--quiet")
    assert done.returncode == 1
    assert "timeout" in done.stdout


def test_cli_exit_status_2_names_the_bad_input(tmp_path):
    missing = _cli("simulate", str(tmp_path / "nope.yaml"))
    assert missing.returncode == 2
    assert "nope.yaml" in missing.stderr
    assert "Traceback" not in missing.stderr
    assert len(missing.stderr.strip().splitlines()) == 1
    start = _cli("simulate", str(SCENARIOS / "fig10_mixed_shapes.yaml"),
                 "--start", "7")
    assert start.returncode == 2
    assert "--start 7" in start.stderr


def test_package_exports():
    for name in ("DifferentialDrivePlant", "SonarRing", "AdaptivePathPlanner",
                 "PIController", "Mode", "RobotParams", "SonarParams",
                 "PlannerParams", "ControllerParams", "load_scenario",
                 "build_diagram", "simulate"):
        assert hasattr(drake_adaptive, name), name


def test_cli_open_world_has_no_clearance(tmp_path):
    world = tmp_path / "open.yaml"
    world.write_text("name: open\ngoal: [1.0, 0.0]\nstarts:\n"
                     "  - [0.0, 0.0, 0.0]\nobstacles: []\n")
    table = _cli("simulate", str(world), "--quiet")
    assert table.returncode == 0, table.stderr
    assert "open" in table.stdout and "reached" in table.stdout
    header, row = table.stdout.splitlines()[:2]
    assert header.split()[6] == "goal_miss_m"
    assert 0.0 <= float(row.split()[6]) <= 0.05
    as_json = _cli("simulate", str(world), "--quiet", "--json")
    assert json.loads(as_json.stdout)["min_clearance"] is None
