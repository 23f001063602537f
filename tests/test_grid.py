"""The grid searches and the distance transform of geometry/grid.py against
brute force on small random grids."""

import heapq
import math

import numpy as np
import pytest

from drake_adaptive.geometry.grid import (
    connected4, distance_to_points, shortest_length,
    shortest_path)

STEPS = [(di, dj) for di in (-1, 0, 1) for dj in (-1, 0, 1) if di or dj]


def _brute_dijkstra(cost, seeds, goal, cut_corners):
    """Plain heapq Dijkstra over the same step rule: the cheapest cost from
    the seeds to each goal cell, min over them (inf if none)."""
    nx, ny = cost.shape
    best = {}
    heap = [(0.0, s) for s in seeds if np.isfinite(cost[s])]
    while heap:
        d, (i, j) = heapq.heappop(heap)
        if (i, j) in best:
            continue
        best[(i, j)] = d
        for di, dj in STEPS:
            a, b = i + di, j + dj
            if not (0 <= a < nx and 0 <= b < ny) or not np.isfinite(
                    cost[a, b]):
                continue
            if di and dj and not cut_corners and not (
                    np.isfinite(cost[i + di, j]) and
                    np.isfinite(cost[i, j + dj])):
                continue
            step = math.sqrt(2.0) if di and dj else 1.0
            heapq.heappush(heap, (d + step * cost[a, b], (a, b)))
    return min((best.get(tuple(g), math.inf) for g in np.argwhere(goal)),
               default=math.inf)


def _random_costs(rng, shape, blocked=0.3):
    cost = 1.0 + 4.0 * rng.random(shape)
    cost[rng.random(shape) < blocked] = np.inf
    return cost


def _path_cost(cost, path):
    total = 0.0
    for (i, j), (a, b) in zip(path[:-1], path[1:]):
        di, dj = a - i, b - j
        assert max(abs(di), abs(dj)) == 1, "not a grid step"
        if di and dj:
            assert np.isfinite(cost[i + di, j]) and np.isfinite(
                cost[i, j + dj]), "a diagonal step cut a corner"
        total += (math.sqrt(2.0) if di and dj else 1.0) * cost[a, b]
    return total


def test_a_star_path_is_as_cheap_as_brute_force_and_cuts_no_corner():
    rng = np.random.default_rng(7)
    found = 0
    for _ in range(60):
        cost = _random_costs(rng, (14, 11))
        start, goal = (0, 0), (13, 10)
        cost[start] = cost[goal] = 1.0
        target = np.zeros(cost.shape, bool)
        target[goal] = True
        expected = _brute_dijkstra(cost, [start], target, cut_corners=False)
        path = shortest_path(cost, start, goal)
        if math.isinf(expected):
            assert len(path) == 0
            continue
        found += 1
        assert tuple(path[0]) == start and tuple(path[-1]) == goal
        assert _path_cost(cost, path) == pytest.approx(expected, rel=1e-12)
    assert found > 20  # the random grids do have paths


def test_dijkstra_length_from_seeds_to_a_goal_set_is_brute_forces():
    rng = np.random.default_rng(11)
    for _ in range(40):
        passable = rng.random((30, 25)) > 0.35
        seeds = [(0, 0), (0, 24), (3, 5)]
        goal = np.zeros(passable.shape, bool)
        goal[26:, 18:] = True
        for cut in (True, False):
            expected = _brute_dijkstra(np.where(passable, 1.0, np.inf),
                                       seeds, goal, cut_corners=cut)
            got = shortest_length(passable, [s[0] for s in seeds],
                                  [s[1] for s in seeds], goal,
                                  cut_corners=cut)
            assert got == pytest.approx(expected, rel=1e-12) or (
                math.isinf(got) and math.isinf(expected))


def test_a_long_open_search_grows_its_heap_and_stays_exact():
    # An open 120 x 120 grid of random costs: the heap holds ~700 entries
    # at its fullest (counted with a heapq replica), past its first room
    # of 2 (nx + ny) + 9 = 489, so it is grown on the way.
    rng = np.random.default_rng(3)
    cost = 1.0 + 9.0 * rng.random((120, 120))
    goal = np.zeros(cost.shape, bool)
    goal[119, 119] = True
    expected = _brute_dijkstra(cost, [(0, 0)], goal, cut_corners=False)
    path = shortest_path(cost, (0, 0), (119, 119))
    assert _path_cost(cost, path) == pytest.approx(expected, rel=1e-12)


def test_corners_are_cut_only_when_asked():
    # Two free cells touching at a corner, the other two blocked.
    cost = np.array([[1.0, np.inf], [np.inf, 1.0]])
    goal = np.array([[False, False], [False, True]])
    assert len(shortest_path(cost, (0, 0), (1, 1))) == 0
    assert shortest_length(np.isfinite(cost), [0], [0], goal) == \
        pytest.approx(math.sqrt(2.0))
    assert math.isinf(shortest_length(np.isfinite(cost), [0], [0], goal,
                                      cut_corners=False))


def test_an_impassable_seed_is_no_seed():
    passable = np.ones((3, 3), bool)
    passable[0, 0] = False
    goal = np.zeros((3, 3), bool)
    goal[2, 2] = True
    assert math.isinf(shortest_length(passable, [0], [0], goal))
    assert shortest_length(passable, [0, 1], [0, 1], goal) == \
        pytest.approx(math.sqrt(2.0))


def test_point_distance_is_the_nearest_point_plus_its_offset_capped():
    rng = np.random.default_rng(7)
    cell, reach = 0.05, 0.37
    for _ in range(20):
        n = rng.integers(0, 8)
        points = rng.uniform(-1.0, 1.0, size=(n, 2))
        offsets = rng.uniform(0.0, 0.2, size=n)
        i0, j0, nx, ny = -25, -22, 50, 47
        grid, plain = distance_to_points(points, offsets, i0, j0, nx, ny,
                                         reach, cell)
        ii, jj = np.meshgrid(np.arange(nx) + i0, np.arange(ny) + j0,
                             indexing="ij")
        expected = np.full((nx, ny), reach)
        expected_plain = np.full((nx, ny), reach)
        for (x, y), e in zip(points, offsets):
            d = np.hypot((ii + 0.5) * cell - x, (jj + 0.5) * cell - y)
            expected = np.minimum(expected, d + e)
            expected_plain = np.minimum(expected_plain, d)
        np.testing.assert_allclose(grid, expected, rtol=0, atol=1e-12)
        np.testing.assert_allclose(plain, expected_plain, rtol=0, atol=1e-12)


def test_flood_is_the_4_connected_component_of_the_seeds():
    rng = np.random.default_rng(2)
    for _ in range(20):
        free = rng.random((20, 20)) > 0.4
        seen = connected4(free, np.array([0, 10]), np.array([0, 10]))
        # Brute force: grow the set until it stops.
        expected = np.zeros_like(free)
        for s in ((0, 0), (10, 10)):
            expected[s] = free[s]
        while True:
            grown = expected.copy()
            grown[1:] |= expected[:-1]
            grown[:-1] |= expected[1:]
            grown[:, 1:] |= expected[:, :-1]
            grown[:, :-1] |= expected[:, 1:]
            grown &= free
            if (grown == expected).all():
                break
            expected = grown
        assert (seen == expected).all()
