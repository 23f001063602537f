"""The physics robot's path error (``robot.path_error``,
``MULTIBODY_PATH_ERROR``): measured on the shipped robot, and what
``extended``'s stopping rule does with it (``planners/extended.py``,
:func:`path_margin`; docs/multibody.md)."""

import dataclasses
import math

import numpy as np
import pytest

import drake_adaptive as da
from drake_adaptive.loop.robots import robot_for
from drake_adaptive.params import (
    MULTIBODY_PATH_ERROR, PlannerParams, RobotParams)
from drake_adaptive.planners._echo_map import CELL, Plan
from drake_adaptive.planners.extended import PATH_SLACK, path_margin

HORIZON = 5
"""Periods over which the commanded motion is followed: about the
stopping horizon of ``extended`` at 0.4 m/s (a period of latency, 0.4 s
of braking at 1 m/s²)."""


def _run(world, k, robot):
    scenario = next(s for s in da.paper_scenarios() if s.name == world)
    scenario.planner_kind = "extended"
    return scenario, da.simulate(scenario, k, robot=robot)


def _path_errors(result, half_axle, dt):
    """How far the robot's position was, HORIZON periods on, from where
    the logged wheel commands (held a period each, eq. 2) take it."""
    poses = np.asarray(result.poses)
    wheels = np.asarray(result.wheel_velocities)
    errors = []
    for k in range(min(len(poses), len(wheels)) - HORIZON - 1):
        x, y, th = poses[k]
        for v_r, v_l in wheels[k + 1:k + 1 + HORIZON]:
            v, w = 0.5 * (v_r + v_l), (v_r - v_l) / (2.0 * half_axle)
            for _ in range(10):
                x += v * math.cos(th) * dt / 10
                y += v * math.sin(th) * dt / 10
                th += w * dt / 10
        errors.append(math.hypot(poses[k + HORIZON][0] - x,
                                 poses[k + HORIZON][1] - y))
    return np.asarray(errors)


def test_the_shipped_robot_runs_within_its_path_error_of_its_commands():
    scenario, physics = _run("fig7_four_squares", 2, "multibody")
    _, kinematic = _run("fig7_four_squares", 2, "kinematic")
    assert physics.outcome == kinematic.outcome == "reached"
    b, dt = scenario.robot.half_axle, scenario.planner.dt
    slips = _path_errors(physics, b, dt)
    # The error is the tyres' (the kinematic plant drives its commands),
    # and the constant is the physics' largest: not a margin picked
    # above it.
    assert _path_errors(kinematic, b, dt).max() < 0.001
    assert 0.5 * MULTIBODY_PATH_ERROR < slips.max() <= MULTIBODY_PATH_ERROR


def _plan(clearance_at):
    """A straight path along x from 0 to 2 m on a 5 cm grid whose cells
    have a clearance of 1 m, but for ``clearance_at`` {x (m): clearance}."""
    nx, ny = 60, 20
    clearance = np.full((nx, ny), 1.0)
    for x, c in clearance_at.items():
        clearance[int(x / CELL), :] = c
    path = np.array([[(i + 0.5) * CELL, 0.5] for i in range(40)])
    return Plan(path, clearance, (0.0, 0.0), 0.2, (2.0, 0.5))


@pytest.mark.parametrize("clearance_at, pose, expected", [
    ({}, (0.3, 0.5), 0.04),                # room: the whole error
    ({0.6: 0.225}, (0.3, 0.5), 0.025 - PATH_SLACK),  # a gap the path needs
    ({0.6: 0.205}, (0.3, 0.5), 0.0),       # one that leaves no room
    ({1.5: 0.205}, (0.3, 0.5), 0.04),      # beyond the reach
    ({0.1: 0.205}, (0.3, 0.5), 0.04),      # behind the robot
])
def test_the_margin_is_the_error_where_the_path_leaves_room(
        clearance_at, pose, expected):
    margin = path_margin(_plan(clearance_at), pose, body=0.2,
                         path_error=0.04, reach=0.65)
    assert margin == pytest.approx(expected)


def test_no_error_or_no_plan_is_no_margin():
    assert path_margin(_plan({}), (0.3, 0.5), body=0.2, path_error=0.0,
                       reach=0.65) == 0.0
    assert path_margin(None, (0.3, 0.5), body=0.2, path_error=0.04,
                       reach=0.65) == 0.0


def test_the_physics_robot_of_extended_gets_the_path_error():
    p = PlannerParams()
    assert robot_for("extended", RobotParams(), p,
                     physics=True).path_error == MULTIBODY_PATH_ERROR
    assert robot_for("extended", RobotParams(), p).path_error == 0.0
    assert robot_for("extended", RobotParams(path_error=0.01), p,
                     physics=True).path_error == 0.01
    assert robot_for("paper", RobotParams(), p,
                     physics=True).path_error == 0.0
    off = dataclasses.replace(p, speed_rule=False)
    assert robot_for("extended", RobotParams(), off,
                     physics=True).path_error == 0.0


@pytest.mark.parametrize("world, k", [("fig8_u_shapes", 0),
                                      ("fig7_four_squares", 1)])
def test_the_multibody_robot_keeps_a_tenth_of_a_metre(world, k):
    """The two runs that came nearest before the rule (0.071 m and
    0.084 m; docs/multibody.md has all seven)."""
    _, result = _run(world, k, "multibody")
    assert result.outcome == "reached", result.reason
    assert result.min_clearance >= 0.1, result.min_clearance
