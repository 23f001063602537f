"""Reachability on small worlds whose one way out is just wider or just
narrower than the body."""

import math
import os

import pytest

from drake_adaptive.worlds.barn import load_barn_scenario
from drake_adaptive.geometry.obstacles import Box, Circle
from drake_adaptive.loop.judge import JudgeCriteria
from drake_adaptive.worlds.reachability import reachability
from drake_adaptive.worlds.scenario import Scenario

DATA = os.path.join(os.path.dirname(__file__), "data", "barn")


def _room(gap: float) -> Scenario:
    """A 1.2 m square room round the start, walls 0.1 m thick, one door of
    width ``gap`` in the top wall; the object outside, above it."""
    side, t = 1.2, 0.1
    left = (side - gap) / 2.0
    walls = [
        Box(center=[side / 2, -t / 2], size=[side + 2 * t, t]),
        Box(center=[-t / 2, side / 2], size=[t, side]),
        Box(center=[side + t / 2, side / 2], size=[t, side]),
        Box(center=[left / 2, side + t / 2], size=[left, t]),
        Box(center=[side - left / 2, side + t / 2], size=[left, t]),
    ]
    return Scenario(name=f"door_{gap}", goal=[0.6, 2.0],
                    starts=[[0.6, 0.5, math.pi / 2]], obstacles=walls)


@pytest.mark.parametrize("gap, expected", [(0.41, True), (0.39, False),
                                           (0.6, True), (0.2, False)])
def test_door_a_little_wider_or_narrower_than_the_body(gap, expected):
    # Body diameter 0.4 m; at h = 2 mm the grids' band is [0.397, 0.405].
    answer = reachability(_room(gap), resolution=0.002, refine=0)
    assert answer.reachable is expected
    assert answer.certain
    if expected:
        # Up and out of the door: the straight 1.5 m less the goal
        # tolerance (0.05 m), to within a cell.
        assert 1.45 - 0.002 <= answer.path_length < 1.45 * 1.09
    else:
        assert math.isnan(answer.path_length)


def test_body_radius_argument():
    room = _room(0.5)
    assert reachability(room).reachable
    assert not reachability(
        room, criteria=JudgeCriteria(body_radius=0.26)).reachable
    # The default criteria take the robot's body, as the judge's do.
    room.robot.body_radius = 0.26
    assert not reachability(room).reachable


def _pocket(planner_tolerance: float) -> Scenario:
    """A goal 0.03 m beyond where the body can reach: 0.17 m from a wall's
    face, where the body's centre comes no closer than 0.2 m."""
    scenario = Scenario(name="pocket", goal=[0.0, 1.83],
                        starts=[[0.0, 0.0, math.pi / 2]],
                        obstacles=[Box(center=[0.0, 2.5], size=[6.0, 1.0])])
    scenario.planner.goal_tolerance = planner_tolerance
    return scenario


def test_a_planner_tolerance_does_not_move_reachability():
    """Reachability is the judge's: within the suites' goal tolerance
    (0.05 m) the pocket's goal is reachable, whatever the planner's
    ``goal_tolerance`` says (0.01 would call it unreachable, 10 would call
    anything reachable)."""
    judged = reachability(_pocket(0.05))
    assert judged.reachable and judged.certain
    for tolerance in (0.01, 0.001, 10.0):
        answer = reachability(_pocket(tolerance))
        assert (answer.reachable, answer.certain, answer.path_length) == (
            judged.reachable, judged.certain, judged.path_length)
    # The case is one a tolerance can move: the judge's own at 0.01 m.
    tight = reachability(_pocket(0.05),
                         criteria=JudgeCriteria(goal_tolerance=0.01))
    assert not tight.reachable and tight.certain


@pytest.mark.parametrize("world", ["door", "disks", "barn", "random"])
def test_every_world_keeps_its_reachability_under_a_planner_tolerance(
        world):
    from drake_adaptive.worlds.overrides import apply_overrides
    from drake_adaptive.worlds.random_worlds import random_world
    scenario = {"door": lambda: _room(0.39), "disks": lambda: _room(0.6),
                "barn": lambda: load_barn_scenario(DATA, 2),
                "random": lambda: random_world(3)}[world]()
    base = reachability(scenario)
    for tolerance in (1e-3, 0.5, 100.0):
        moved = apply_overrides(scenario,
                                [f"planner.goal_tolerance={tolerance}"])
        answer = reachability(moved)
        assert answer.reachable == base.reachable
        assert answer.certain == base.certain
        assert answer.path_length == base.path_length or (
            math.isnan(answer.path_length) and math.isnan(base.path_length))


def test_the_cache_key_ignores_a_planner_tolerance():
    from drake_adaptive.benchmarks.reach_cache import barn_key
    base = barn_key(DATA, 0, None, [])
    assert base and "tol=0.05" in base
    assert barn_key(DATA, 0, None, ["planner.goal_tolerance=0.01"]) == base
    assert barn_key(DATA, 0, None, ["planner.goal_tolerance=3"]) == base
    # The body is the judge's too, so it does move the key.
    assert barn_key(DATA, 0, None, ["robot.body_radius=0.25"]) != base


def test_inside_the_band_is_flagged_uncertain():
    # A door 0.404 m wide at h = 1 cm: the conservative grid cannot prove a
    # way (it needs 0.424 m) and the optimistic one cannot refute it.
    answer = reachability(_room(0.404), resolution=0.01, refine=0)
    assert not answer.reachable and answer.optimistic
    assert not answer.certain
    # Refined to 2.5 mm the band is [0.3965, 0.406]: still in it; to
    # 1.25 mm, [0.398, 0.403]: proved.
    assert not reachability(_room(0.404), resolution=0.01,
                            refine=2).certain
    refined = reachability(_room(0.404), resolution=0.01, refine=3)
    assert refined.certain and refined.reachable
    assert refined.resolution == 0.00125


def test_open_plane_goes_round_the_outside():
    # A wall across the way with no gap, but the plane is unbounded.
    scenario = Scenario(name="wall", goal=[0.0, 2.0],
                        starts=[[0.0, 0.0, 0.0]],
                        obstacles=[Box(center=[0.0, 1.0], size=[3.0, 0.1])])
    answer = reachability(scenario)
    assert answer.reachable and answer.path_length > 2.0 * 1.5


def test_two_disks_gap():
    # BARN-like: two cylinders, the gap between them vs the body.
    def pair(gap):
        r = 0.075
        return Scenario(name="pair", goal=[0.0, 1.0], starts=[[0.0, -1.0, 0]],
                        obstacles=[Circle(center=[-(gap / 2 + r) - 3 * k * r,
                                                  0.0], radius=r)
                                   for k in range(20)]
                        + [Circle(center=[(gap / 2 + r) + 3 * k * r, 0.0],
                                  radius=r) for k in range(20)])
    # A row of cylinders 2.25 m... each way: going round is longer than
    # through, so the path length tells which way was found.
    through = reachability(pair(0.45), resolution=0.005)
    around = reachability(pair(0.35), resolution=0.005)
    assert through.reachable and through.path_length < 2.2
    assert around.reachable and around.path_length > 4.0


def test_barn_world_is_reachable():
    answer = reachability(load_barn_scenario(DATA, 0))
    assert answer.reachable and answer.certain
    # The way through the field is no shorter than start to goal.
    assert 10.0 <= answer.path_length < 12.0


@pytest.mark.parametrize("shift", [0.0, 0.0025, 0.005, 0.0075])
def test_band_is_as_documented(shift):
    # Whatever the grid's offset, at h = 1 cm a door wider than
    # 0.4 + (1 + √2) h is proved passable and one narrower than 0.4 - √2 h
    # is proved impassable.
    def shifted(gap):
        room = _room(gap)
        for wall in room.obstacles:
            wall.center = [wall.center[0] + shift, wall.center[1]]
        room.starts[0][0] += shift
        room.goal[0] += shift
        return room
    assert reachability(shifted(0.425), resolution=0.01,
                        refine=0).reachable
    assert not reachability(shifted(0.385), resolution=0.01,
                            refine=0).optimistic
