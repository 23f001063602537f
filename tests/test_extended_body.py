"""``extended`` on a larger body (issue 16, item 3): where the ring is
blind beside the rim, the echo map stands in for it (the stopping rule
brakes for a remembered echo there); the map's escape zone is a length,
not body radii."""

import dataclasses
import math

from drake_adaptive.mode import Mode
from drake_adaptive.params import RobotParams, SonarParams
from drake_adaptive.planners._echo_map import CELL, EchoMap
from drake_adaptive.planners.extended import (
    CELL_SPREAD, ExtendedPlanner, free_distance,
    unseen_echoes)

D_E = 0.65
FREE = [D_E] * 8
JACKAL = 0.335


def _jackal():
    return (RobotParams(body_radius=JACKAL),
            SonarParams(mount_radius=JACKAL))


def _at(pose, bearing_deg, rim_gap, body=JACKAL):
    """The world point at body bearing ``bearing_deg``, ``rim_gap`` from
    the rim of a body of radius ``body`` at ``pose``."""
    a = pose[2] + math.radians(bearing_deg)
    return (pose[0] + (body + rim_gap) * math.cos(a),
            pose[1] + (body + rim_gap) * math.sin(a))


def _cell(point):
    return (math.floor(point[0] / CELL), math.floor(point[1] / CELL))


def test_unseen_echoes_are_those_in_no_cone():
    """Between the cones of s1 (90°) and s2 (50°) the rim is blind, and so
    is the rear; on s4's centre line it is not. Caught the mutant that counts
    every point (``seen`` never set) and the one that counts none."""
    _, sonar = _jackal()
    pose = (1.0, 2.0, 0.3)
    wedge = _at(pose, 70.0, 0.05)
    rear = _at(pose, 180.0, 0.1)
    ahead = _at(pose, 10.0, 0.3)  # on s4's centre line
    far = _at(pose, 70.0, 2.0)
    got = unseen_echoes(pose, [wedge, rear, ahead, far], sonar, reach=1.0)
    assert got == (wedge, rear)
    # The right side's wedge (s7/s8) too.
    assert unseen_echoes(pose, [_at(pose, -70.0, 0.05)], sonar, 1.0)


def test_free_distance_counts_remembered_echoes_as_cell_discs():
    """A remembered echo 70° off the heading and 3 cm off the rim lies in
    the path of the body driving ahead once its cell's spread is counted.
    Caught the mutant that ignores ``remembered``."""
    _, sonar = _jackal()
    pose = (0.0, 0.0, 0.0)
    point = _at(pose, 70.0, 0.03)
    assert free_distance(pose, FREE, 0.0, sonar, JACKAL) == D_E
    assert free_distance(pose, FREE, 0.0, sonar, JACKAL, [point],
                         CELL_SPREAD) == 0.0
    # Behind the body it is not in the way ahead.
    assert free_distance(pose, FREE, 0.0, sonar, JACKAL,
                         [_at(pose, 120.0, 0.03)], CELL_SPREAD) == D_E


def _tracking_memory(planner, pose, goal, cells, **fields):
    memory = planner.initial_memory()
    memory, mode, _ = planner.step(memory, pose, FREE, goal)
    assert mode == Mode.MOTION_TRACKING
    return dataclasses.replace(memory, echoes=EchoMap.of_cells(cells),
                               **fields)


def test_the_stopping_rule_brakes_for_a_remembered_echo_in_a_blind_wedge():
    """Every reading clear, the map holding a cell beside the rim in the
    s1/s2 wedge: the Jackal's planner does not drive on into it (BARN 12
    and 132 at R = 0.335 hit such a cylinder at 0.4 m/s). Caught the
    mutant ``remembered=()`` in ``ExtendedPlanner.step``."""
    robot, sonar = _jackal()
    planner = ExtendedPlanner(robot=robot, sonar=sonar)
    pose, goal = (0.0, 0.0, 0.0), (5.0, 0.0)
    cell = _cell(_at(pose, 70.0, 0.02))
    memory = _tracking_memory(planner, pose, goal, [cell], speed=0.3,
                              last_pose=(-0.03, 0.0, 0.0))
    memory, mode, _ = planner.step(memory, pose, FREE, goal)
    assert mode == Mode.MOTION_TRACKING
    assert cell in memory.echoes
    assert memory.speed == 0.0
    # The same map without that cell: it drives on.
    clear = _tracking_memory(planner, pose, goal, [_cell((-3.0, 3.0))],
                             speed=0.3, last_pose=(-0.03, 0.0, 0.0))
    clear, _, _ = planner.step(clear, pose, FREE, goal)
    assert clear.speed > 0.3


def test_a_cell_beside_the_path_within_half_a_cell_does_not_stop_the_robot():
    """The stopping rule takes a remembered echo at its cell's centre, as
    the map's search does: a blind cell whose centre passes 0.5-3 cm
    outside the body's corridor ahead lets the robot drive on. Caught the
    mutant ``spread=CELL_SPREAD`` in ``ExtendedPlanner.step``."""
    robot, sonar = _jackal()
    planner = ExtendedPlanner(robot=robot, sonar=sonar)
    # A row of cell centres 1.5 cm outside the corridor's left edge.
    y0 = 7.5 * CELL - (JACKAL + 0.015)
    pose, goal = (0.0, y0, 0.0), (5.0, y0)
    # The nearest such cell ahead of abeam (the one the body reaches first).
    beside = min(((i, 7) for i in range(1, 12) if unseen_echoes(
        pose, [((i + 0.5) * CELL, 7.5 * CELL)], sonar, 1.0)),
        key=lambda c: c[0])
    assert free_distance(pose, FREE, 0.0, sonar, JACKAL, [(
        (beside[0] + 0.5) * CELL, 7.5 * CELL)], CELL_SPREAD) < 0.2
    memory = _tracking_memory(planner, pose, goal, [beside], speed=0.3,
                              last_pose=(-0.03, y0, 0.0))
    memory, mode, _ = planner.step(memory, pose, FREE, goal)
    assert mode == Mode.MOTION_TRACKING and beside in memory.echoes
    assert memory.speed > 0.3


def _ring_with_gap(centre, radius, gap):
    """Echo cells on a circle round ``centre``, but for a gap of width
    ``gap`` (m) at its bottom."""
    cells = set()
    for k in range(720):
        a = 2.0 * math.pi * k / 720
        x = centre[0] + radius * math.cos(a)
        y = centre[1] + radius * math.sin(a)
        if y < centre[1] and abs(x - centre[0]) < gap / 2.0:
            continue
        cells.add(_cell((x, y)))
    return EchoMap.of_cells(cells)


def test_the_escape_zone_is_a_length_not_body_radii():
    """A Jackal 0.3 m below a 0.6 m gap (narrower than its 0.67 m) that
    closes a ring round the object: the path would cross 0.3 m of blocked
    cells, 0.15-0.45 m ahead, beyond the 0.3 m escape zone, so there is no
    path; a 0.2 m body passes the gap. Caught the mutant ``ESCAPE *
    body_radius / 0.2`` (the zone as 1.5 R, 0.5 m here)."""
    from drake_adaptive.planners._echo_map import plan_path
    goal = (0.02, 1.32)
    echoes = _ring_with_gap(goal, 1.0, 0.6)
    start = (0.02, goal[1] - 1.0 - 0.3)
    assert plan_path(echoes, start, goal, body_radius=JACKAL,
                     margin=0.0) is None
    assert plan_path(echoes, start, goal, body_radius=0.2,
                     margin=0.0) is not None
