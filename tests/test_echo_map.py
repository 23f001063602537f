"""The ``extended`` planner's echo map (``echo_map``): the map, the path
search on it, the carrot and how the planner steers by them."""

import copy
import dataclasses
import math
import os

import numpy as np
import pytest

import drake_adaptive as da
from drake_adaptive.mode import Mode
from drake_adaptive.params import PlannerParams, SonarParams
from drake_adaptive.planners._echo_map import (
    CARROT_REACH, CELL, LOOKAHEAD, EchoMap, _block, carrot, echo_spread,
    plan_path)
from drake_adaptive.planners.extended import (
    ExtendedMemory, ExtendedPlanner, path_side,
    way_is_clear)
from drake_adaptive.planners.paper import LEFT_TURN, RIGHT_TURN, in_the_way
from drake_adaptive.systems.beams import echo_points
from drake_adaptive.worlds.barn import load_barn_scenario

D_E = 0.65
BODY = 0.2
DATA = os.path.join(os.path.dirname(__file__), "data", "barn")


def _wall(u0, u1, v):
    """Echo cells along v = const from u0 to u1."""
    return {(math.floor(u / CELL), math.floor(v / CELL))
            for u in np.arange(u0, u1 + 1e-9, CELL / 2)}


def _clearance(path, cells):
    centres = (np.array(sorted(cells), dtype=float) + 0.5) * CELL
    return np.hypot(path[:, None, 0] - centres[None, :, 0],
                    path[:, None, 1] - centres[None, :, 1]).min(axis=1)


def test_path_goes_round_a_wall_and_through_a_wide_gap_only():
    # A wall across the way from u = -1 to 3: round its left end.
    wall = _wall(-1.0, 3.0, 2.0)
    plan = plan_path(EchoMap.of_cells(wall), (0.0, 0.0), (0.0, 4.0),
                     body_radius=BODY, margin=0.05)
    assert plan is not None
    assert plan.path[:, 0].min() < -1.0 - BODY
    assert _clearance(plan.path, wall).min() >= BODY + 0.05
    assert tuple(plan.path[-1]) == (0.0, 4.0)
    # A wall from u = -3 to 3 with a gap of 0.8 m at u in [0.5, 1.3]:
    # through the gap, not round the ends.
    gapped = _wall(-3.0, 0.5, 2.0) | _wall(1.3, 3.0, 2.0)
    plan = plan_path(EchoMap.of_cells(gapped), (0.0, 0.0), (0.0, 4.0),
                     body_radius=BODY, margin=0.05)
    crossing = plan.path[np.argmin(abs(plan.path[:, 1] - 2.0))]
    assert 0.5 < crossing[0] < 1.3
    # A gap of 0.3 m is narrower than the body: round an end.
    narrow = _wall(-3.0, 0.5, 2.0) | _wall(0.8, 3.0, 2.0)
    plan = plan_path(EchoMap.of_cells(narrow), (0.0, 0.0), (0.0, 4.0),
                     body_radius=BODY, margin=0.05)
    assert plan.path[:, 0].min() < -3.0 or plan.path[:, 0].max() > 3.0


def test_an_enclosed_object_has_no_path():
    ring = {(math.floor((2.0 + math.cos(a)) / CELL),
             math.floor((2.0 + math.sin(a)) / CELL))
            for a in np.linspace(0.0, 2.0 * math.pi, 400)}
    assert plan_path(EchoMap.of_cells(ring), (0.0, 0.0), (2.0, 2.0),
                     body_radius=BODY, margin=0.05) is None


def test_carrot_is_the_farthest_visible_point_within_the_lookahead():
    wall = _wall(-1.0, 3.0, 2.0)
    plan = plan_path(EchoMap.of_cells(wall), (0.0, 0.0), (0.0, 4.0),
                     body_radius=BODY, margin=0.05)
    aim = carrot(plan, (0.0, 0.0, 0.0))
    # Up and to the left, towards the wall's end, pushed out to the reach.
    assert aim[0] < 0.0 and aim[1] > 0.0
    assert math.hypot(*aim) == pytest.approx(max(LOOKAHEAD, CARROT_REACH),
                                             abs=CELL)
    # Near the object the carrot is the object itself.
    assert carrot(plan, (0.0, 3.5, 0.0)) == (0.0, 4.0)


def test_map_is_immutable_and_a_tick_without_news_keeps_it():
    s = SonarParams()
    pose = (0.0, 0.0, 0.0)
    front = [D_E, D_E, D_E, 0.3, 0.3, D_E, D_E, D_E]
    empty = EchoMap()
    one, added = empty.with_echoes(pose, front, s)
    assert len(empty) == 0 and len(one) == len(added) == 2
    same, added = one.with_echoes(pose, front, s)
    assert same is one and added == ()
    # Drake copies abstract state with deepcopy: the map copies as itself.
    assert copy.deepcopy(one) is one
    memory = ExtendedMemory(echoes=one)
    assert copy.deepcopy(memory).echoes is one


def test_a_centre_line_that_passes_a_cell_erases_it():
    s = SonarParams()
    pose = (0.0, 0.0, 0.0)
    # s4's centre line points at +10°, from its sonar on the body edge.
    beam = math.radians(10.0)
    x = s.mount_radius + 0.3
    cell = (math.floor(x * math.cos(beam) / CELL),
            math.floor(x * math.sin(beam) / CELL))
    phantom = EchoMap.of_cells({cell})
    # A reading beyond the cell (here none: d_e): the ray passed it.
    cleared, _ = phantom.with_echoes(pose, [D_E] * 8, s)
    assert cell not in cleared
    # A reading nearer than the cell: the ray stopped before it.
    near = [D_E, D_E, D_E, 0.1, D_E, D_E, D_E, D_E]
    kept, _ = phantom.with_echoes(pose, near, s)
    assert cell in kept


def test_an_echo_inside_a_cone_nearer_than_its_reading_is_erased():
    s = SonarParams()
    pose = (0.0, 0.0, 0.0)
    # s4's cone: centre line at +10°, 30° wide, from its sonar on the
    # body edge. A phantom 12° off that line (inside the cone, far from
    # the centre line) at 0.3 m from the sonar.
    beam = math.radians(10.0)
    mount = (s.mount_radius * math.cos(beam), s.mount_radius * math.sin(beam))
    off = beam + math.radians(12.0)
    point = (mount[0] + 0.3 * math.cos(off), mount[1] + 0.3 * math.sin(off))
    phantom = EchoMap.of_points([point])
    cell = (math.floor(point[0] / CELL), math.floor(point[1] / CELL))
    # The sonar reports the nearest echo in its cone: a reading of d_e
    # says nothing is there.
    cleared, _ = phantom.with_echoes(pose, [D_E] * 8, s)
    assert cell not in cleared
    # A reading nearer than the point: the cone stopped before it.
    near = [D_E, D_E, D_E, 0.2, D_E, D_E, D_E, D_E]
    kept, _ = phantom.with_echoes(pose, near, s)
    assert cell in kept
    # A one-ray sonar sees its centre line only: the point stays.
    one_ray = dataclasses.replace(s, rays_per_beam=1)
    assert cell in phantom.with_echoes(pose, [D_E] * 8, one_ray)[0]


def test_an_echo_blocks_the_path_only_where_it_surely_touches_the_body():
    # Two walls across the way with a gap narrower than the body's
    # diameter between the echo points (R = the Jackal's 0.335 m, gap
    # 2R - 0.1 m). Taken as exact (spread 0) they close the gap; seen
    # from d_e each echo may lie echo_spread(d_e) along its arc, farther
    # from the gap: not surely touching, so the path goes through.
    s = SonarParams()
    body = 0.335
    half_gap = body - 0.05
    left = [(u, 2.0) for u in np.arange(-3.0, -half_gap + 1e-9, CELL / 2)]
    right = [(u, 2.0) for u in np.arange(half_gap, 3.0 + 1e-9, CELL / 2)]
    points = left + right
    far = echo_spread(D_E, s)
    assert far == pytest.approx(2.0 * D_E * math.sin(math.radians(7.5)))

    def crossing(spread):
        plan = plan_path(EchoMap.of_points(points, [spread] * len(points)),
                         (0.0, 0.0), (0.0, 4.0), body_radius=body,
                         margin=0.0)
        return plan.path[np.argmin(abs(plan.path[:, 1] - 2.0))]

    assert abs(crossing(far)[0]) < half_gap
    # Exact echoes (or echoes seen from near the wall) close it: the
    # path goes round an end.
    assert abs(crossing(0.0)[0]) > 3.0
    assert abs(crossing(echo_spread(0.05, s))[0]) > 3.0
    # A gap that may touch costs more than free cells: with walls of 1 m
    # a side the way round is the cheaper one, with walls of 3 m the gap.
    short = [p for p in points if abs(p[0]) <= 1.0 + 1e-9]
    plan = plan_path(EchoMap.of_points(short, [far] * len(short)),
                     (0.0, 0.0), (0.0, 4.0), body_radius=body, margin=0.0)
    assert abs(plan.path[np.argmin(abs(plan.path[:, 1] - 2.0))][0]) > 1.0


def test_an_echo_seen_again_from_nearer_keeps_the_nearer_point():
    s = SonarParams()
    # s4 (centre line +10°) reads an echo at 0.6 m, then the robot, 0.3 m
    # nearer along that line, reads it at 0.3 m.
    beam = math.radians(10.0)
    first, added = EchoMap().with_echoes(
        (0.0, 0.0, 0.0), [D_E, D_E, D_E, 0.6, D_E, D_E, D_E, D_E], s, 1)
    assert len(added) == 1
    assert first.spreads() == pytest.approx([echo_spread(0.6, s)])
    nearer = (0.3 * math.cos(beam), 0.3 * math.sin(beam), 0.0)
    second, _ = first.with_echoes(
        nearer, [D_E, D_E, D_E, 0.3, D_E, D_E, D_E, D_E], s, 2)
    assert second.spreads() == pytest.approx([echo_spread(0.3, s)])
    # Seen again from farther: the nearer look is kept.
    third, _ = second.with_echoes(
        (0.0, 0.0, 0.0), [D_E, D_E, D_E, 0.6, D_E, D_E, D_E, D_E], s, 20)
    assert third.spreads() == pytest.approx([echo_spread(0.3, s)])


def test_a_map_reads_the_same_as_a_fresh_copy_of_its_cells():
    # with_echoes keeps what it read of the blocks round the robot from
    # map to map (EchoMap._near_blocks); a copy of the same cells with
    # nothing kept must give the same map and the same added cells, tick
    # after tick, as the robot crosses blocks and the map gains, renews,
    # erases and forgets cells.
    s = SonarParams()
    rng = np.random.default_rng(3)
    posts = rng.uniform(-2.0, 2.0, (40, 2))
    echoes = EchoMap()
    gained = erased = 0
    for step in range(1, 600):
        t = 0.01 * step
        pose = np.array([1.2 * math.cos(t), 1.2 * math.sin(t),
                         t + math.pi / 2 + rng.uniform(-0.5, 0.5)])
        # The nearest post's distance from each sonar, less a random
        # part of its radius: echoes that move, so that some are erased.
        ranges = [min(D_E, float(np.hypot(*(posts - m).T).min())
                      - rng.uniform(0.0, 0.15))
                  for m in echo_points(pose, [0.0] * 8, s)]
        new, added = echoes.with_echoes(pose, ranges, s, step)
        again, added_again = EchoMap(echoes.blocks).with_echoes(
            pose, ranges, s, step)
        assert new.blocks == again.blocks
        assert added == added_again
        assert np.array_equal(new.points(), again.points())
        gained += len(added)
        erased += sum(tuple(c) not in new for c in echoes.array().tolist())
        if step % 100 == 0:
            new = new.forgetting(step - 50)
        echoes = new
    assert gained > 50 and erased > 10


def test_path_side_goes_round_by_the_carrot():
    s = SonarParams()
    front = [D_E, D_E, D_E, 0.2, 0.2, D_E, D_E, D_E]
    assert path_side((0.0, 0.0, 0.0), front, (1.0, 1.0), s) == LEFT_TURN
    assert path_side((0.0, 0.0, 0.0), front, (1.0, -1.0), s) == RIGHT_TURN
    # Straight behind the echo or no echo: no side.
    assert path_side((0.0, 0.0, 0.0), front, (3.0, 0.3), s) is None
    assert path_side((0.0, 0.0, 0.0), [D_E] * 8, (1.0, 1.0), s) is None


def _first_step(params, memory):
    planner = ExtendedPlanner(params=params)
    front = [D_E, D_E, D_E, 0.2, 0.2, D_E, D_E, D_E]
    return planner.step(memory, [0.0, 0.0, 0.0], front, [5.0, 0.0])


def test_at_a_hit_the_robot_goes_round_by_the_side_of_the_path():
    # Met head-on, eq. (7) ties and turns right (t_r = 1). The map knows
    # the wall ahead reaches far to the right and ends 0.3 m to the left:
    # the path, and so t_r, goes left.
    wall = {(math.floor(0.45 / CELL), math.floor(v / CELL))
            for v in np.arange(-3.0, 0.3, CELL / 2)}
    params = PlannerParams()
    memory, mode, _ = _first_step(
        dataclasses.replace(params, echo_map=False), ExtendedMemory())
    assert mode == Mode.OBSTACLE_AVOIDANCE and memory.paper.t_r == RIGHT_TURN
    memory, mode, _ = _first_step(
        params, ExtendedMemory(echoes=EchoMap.of_cells(wall)))
    assert memory.plan is not None
    assert mode == Mode.OBSTACLE_AVOIDANCE and memory.paper.t_r == LEFT_TURN


def test_with_no_path_on_the_map_the_planner_falls_back():
    # The object (5, 0) walled in on the map: no path, so the step is the
    # reactive one, exactly as with the switch off.
    ring = {(math.floor((5.0 + 0.8 * math.cos(a)) / CELL),
             math.floor(0.8 * math.sin(a) / CELL))
            for a in np.linspace(0.0, 2.0 * math.pi, 400)}
    walled = ExtendedMemory(echoes=EchoMap.of_cells(ring))
    on_memory, on_mode, on_reference = _first_step(PlannerParams(), walled)
    assert on_memory.plan is None
    off_memory, off_mode, off_reference = _first_step(
        PlannerParams(echo_map=False), ExtendedMemory())
    assert on_mode == off_mode and on_reference == off_reference
    assert on_memory.paper == off_memory.paper


def test_barn_world_2_is_reached_with_the_echo_map_only():
    """Vendored BARN world 2: the reactive additions alone follow the
    cylinders round (at the paper's turn speed they stopped ``stuck``,
    6.9 m from the object; turning on the spot at ``rotation_speed`` they
    arrive by a 21.3 m way); with the echo map the robot reaches it by a
    path shorter than the reference (10.3 m)."""
    scenario = load_barn_scenario(DATA, 2)
    scenario.planner_kind = "extended"
    on = da.simulate(scenario, 0)
    assert on.outcome == "reached", on.reason
    assert on.min_clearance > 0.0
    scenario.planner.echo_map = False
    off = da.simulate(scenario, 0)
    assert off.outcome != "reached" or (
        off.path_length > 1.5 * on.path_length), off.path_length
    assert on.path_length < off.path_length


def test_way_is_clear_is_the_body_corridor_with_the_cone_arcs():
    s = SonarParams()
    pose, aim = (0.0, 0.0, 0.0), (2.0, 0.0)
    assert way_is_clear(pose, [D_E] * 8, aim, s, BODY)
    # s4 (+10°) echo at 0.4 m: its whole arc lies in the corridor.
    ahead = [D_E, D_E, D_E, 0.4, D_E, D_E, D_E, D_E]
    assert not way_is_clear(pose, ahead, aim, s, BODY)
    # s1 (+90°) echo at 0.3 m: beside the body, outside the corridor...
    beside = [0.3] + [D_E] * 7
    assert way_is_clear(pose, beside, aim, s, BODY)
    # ...and the paper's "direct front" test calls an s3 (+30°) echo at
    # 0.5 m in the way, though its nearest arc point (+15°) lies
    # 0.7 sin 15° = 0.18 m off the line: inside the 0.2 m corridor.
    s3 = [D_E, D_E, 0.5, D_E, D_E, D_E, D_E, D_E]
    assert not way_is_clear(pose, s3, aim, s, BODY)
    # s2 (+50°) at 0.5 m: its arc comes no nearer than 0.7 sin 35° = 0.4 m.
    s2 = [D_E, 0.5, D_E, D_E, D_E, D_E, D_E, D_E]
    assert way_is_clear(pose, s2, aim, s, BODY)
    assert in_the_way(s3, params=PlannerParams(), sonar=s)
    assert in_the_way([D_E, D_E, D_E, D_E, D_E, 0.6, D_E, D_E],
                      params=PlannerParams(), sonar=s)
    assert way_is_clear(pose, [D_E, D_E, D_E, D_E, D_E, 0.6, D_E, D_E], aim,
                        s, BODY)


def test_an_avoidance_is_not_left_for_the_carrot_within_a_second():
    planner = ExtendedPlanner(params=PlannerParams())
    goal = [5.0, 0.0]
    front = [D_E, D_E, D_E, 0.2, 0.2, D_E, D_E, D_E]
    memory, mode, _ = planner.step(ExtendedMemory(), [0.0, 0.0, 0.0],
                                   front, goal)
    assert mode == Mode.OBSTACLE_AVOIDANCE
    # The way ahead is clear at once: still following, until
    # min_follow (1 s of dt = 0.1 s: 10 steps) has passed.
    steps = round(PlannerParams().min_follow / PlannerParams().dt)
    assert steps == 10
    modes = []
    for _ in range(steps + 1):
        memory, mode, _ = planner.step(memory, [0.0, 0.0, 0.0], [D_E] * 8,
                                       goal)
        modes.append(mode)
    assert Mode.MOTION_TRACKING not in modes[:steps - 1]
    assert modes[-1] == Mode.MOTION_TRACKING


def test_a_cell_not_seen_for_forget_after_is_forgotten():
    s = SonarParams()
    pose = (0.0, 0.0, 0.0)
    left = [0.3, D_E, D_E, D_E, D_E, D_E, D_E, D_E]
    (x, y), = echo_points(pose, left, s)[:1]
    echo = (math.floor(x / CELL), math.floor(y / CELL))
    # A cell of the same block just beyond s1's echo (its ray stops
    # short of it), seen at step 0.
    beside = next(c for c in [(echo[0] + 1, echo[1]), (echo[0] - 1, echo[1]),
                              (echo[0], echo[1] + 1), (echo[0], echo[1] - 1)]
                  if _block(c) == _block(echo) and math.hypot(
                      *c) > math.hypot(*echo))
    old = EchoMap.of_cells({beside})
    both, added = old.with_echoes(pose, left, s, step=50)
    assert len(both) == 2 and added == (echo,)
    # At step 55 the old cell is 55 steps old, s1's 5.
    kept = both.forgetting(55 - 10)
    assert len(kept) == 1 and echo in kept
    assert both.forgetting(0) is both
    # Seen again once RESTAMP_STEPS old, a cell is renewed, not added.
    renewed, again = both.with_echoes(pose, left, s, step=65)
    assert again == () and renewed is not both
    assert added[0] in renewed.forgetting(60)
    assert added[0] not in both.forgetting(60)
    # Seen again sooner, nothing changes (no copy).
    same, _ = renewed.with_echoes(pose, left, s, step=66)
    assert same is renewed


def test_keep_right_goes_round_an_obstacle_on_the_line_by_the_right():
    wall = _wall(-1.0, 1.0, 2.0)
    north = plan_path(EchoMap.of_cells(wall), (0.0, 0.0), (0.0, 4.0),
                      body_radius=BODY, margin=0.05, keep_right=0.05)
    # Heading +v, the right is +u: the wall stays on the left.
    assert north.path[:, 0].max() > 1.0 + BODY
    assert north.path[:, 0].min() > -0.1
    south = plan_path(EchoMap.of_cells(wall), (0.0, 4.0), (0.0, 0.0),
                      body_radius=BODY, margin=0.05, keep_right=0.05)
    assert south.path[:, 0].min() < -1.0 - BODY
    # Not worth a detour: a way clearly shorter on the left is still taken.
    short_left = _wall(-0.5, 2.0, 2.0)
    plan = plan_path(EchoMap.of_cells(short_left), (0.0, 0.0), (0.0, 4.0),
                     body_radius=BODY, margin=0.05, keep_right=0.05)
    assert plan.path[:, 0].min() < -0.5 - BODY


def test_two_robots_meeting_head_on_both_arrive():
    # Crossing 2r_0: the two meet head-on, turn the same way and drive off
    # side by side, each mapping the other's trail as a wall that grows as
    # fast as they go (stuck, both, with the map never forgetting).
    from drake_adaptive.benchmarks.crossing import run_crossing
    rows = run_crossing(2, 0, 3, "extended")
    assert [r.outcome for r in rows] == ["reached", "reached"], [
        r.reason for r in rows]


def _crossed_reference(points, pose, body, ranges, mount, width, half):
    """``_crossed`` as it tested every beam (up to 25 Dec 2026): the
    specification of the kernel that tests only the beams near a point's
    bearing."""
    u, v, theta = pose
    out = []
    for n, (x, y) in enumerate(points):
        for k in range(len(body)):
            a = theta + body[k]
            dx, dy = math.cos(a), math.sin(a)
            fx, fy = x - (u + mount * dx), y - (v + mount * dy)
            along = fx * dx + fy * dy
            if along <= 0.0 or along >= ranges[k] - CELL:
                continue
            across = abs(fx * dy - fy * dx)
            if across < width or (math.hypot(fx, fy) < ranges[k] - CELL
                                  and across < along * math.tan(half)):
                out.append(n)
                break
    return out


@pytest.mark.parametrize("ring", ["paper8", "ring16", "laser270"])
def test_the_cells_a_reading_erases_are_those_every_beam_would(ring):
    from drake_adaptive.planners._echo_map import (
        CLEAR_WIDTH, _crossed, cone_half_angle)
    from drake_adaptive.systems.beams import body_beam_angles
    sonar = SonarParams(max_range=2.0).with_ring(ring)
    body = body_beam_angles(sonar)
    half = cone_half_angle(sonar)
    rng = np.random.default_rng(5)
    erased = 0
    for _ in range(60):
        pose = (rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-4, 4))
        ranges = np.where(rng.random(len(body)) < 0.3, sonar.max_range,
                          rng.uniform(0.0, sonar.max_range, len(body)))
        points = np.column_stack([pose[0] + rng.uniform(-2.5, 2.5, 80),
                                  pose[1] + rng.uniform(-2.5, 2.5, 80)])
        got = _crossed(points, *pose, body, ranges, sonar.mount_radius,
                       CLEAR_WIDTH, half).tolist()
        assert got == _crossed_reference(points, pose, body, ranges,
                                         sonar.mount_radius, CLEAR_WIDTH,
                                         half)
        erased += len(got)
    assert erased > 200
