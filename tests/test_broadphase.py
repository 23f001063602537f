"""ObstacleField's broad phase (R-tree, lazily filled cells) against brute
force: the same sonar ranges, candidate sets and signed distances to the
bit, in memory that grows with the obstacles, not with the world's area."""

import math
import tracemalloc

import numpy as np
import pytest

from drake_adaptive import Scenario, SonarParams, SonarRing
from drake_adaptive.systems._kernels import cast_body_rays
from drake_adaptive.geometry import obstacles as geometry
from drake_adaptive.geometry.obstacles import (
    Box, Circle, NearbyObstacles, ObstacleField, Polygon)


def _random_world(rng, count, extent, offset=(0.0, 0.0)):
    """Circles, turned boxes and star-shaped polygons (overlapping freely)
    in an ``extent`` square around ``offset``."""
    obstacles = []
    for i in range(count):
        c = np.asarray(offset) + rng.uniform(-extent / 2, extent / 2, 2)
        kind = i % 3
        if kind == 0:
            obstacles.append(Circle(center=c.tolist(),
                                    radius=float(rng.uniform(0.05, 1.0))))
        elif kind == 1:
            obstacles.append(Box(center=c.tolist(),
                                 size=rng.uniform(0.05, 2.0, 2).tolist(),
                                 angle=float(rng.uniform(0, math.pi))))
        else:
            n = int(rng.integers(3, 9))
            angles = np.sort(rng.uniform(0, 2 * math.pi, n))
            radii = rng.uniform(0.2, 1.5, n)
            obstacles.append(Polygon(vertices=(c + np.c_[
                radii * np.cos(angles), radii * np.sin(angles)]).tolist()))
    return obstacles


# -- brute-force references (the dense code this broad phase replaced) ----

def _numpy_cast(field, origins: np.ndarray, directions: np.ndarray,
              max_range: float, candidates=None) -> np.ndarray:
    """Distance along each ray to the first obstacle boundary, capped at
    ``max_range``. ``origins`` and ``directions`` (unit) are (K, 2). A ray
    that starts inside a disk reads 0. ``candidates`` (from
    :meth:`candidates_near`) limits the search to nearby obstacles."""
    ranges = np.full(len(origins), float(max_range))
    if candidates is None:
        a, d, c, r = field._a, field._d, field._c, field._r
    else:
        edges, disks = ((candidates.edges, candidates.disks)
                        if isinstance(candidates, NearbyObstacles)
                        else candidates)
        a, d = field._a[edges], field._d[edges]
        c, r = field._c[disks], field._r[disks]
    if len(a):
        wx = a[None, :, 0] - origins[:, 0:1]
        wy = a[None, :, 1] - origins[:, 1:2]
        ux, uy = directions[:, 0:1], directions[:, 1:2]
        dx, dy = d[:, 0], d[:, 1]
        denom = ux * dy - uy * dx
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (wx * dy - wy * dx) / denom
            s = (wx * uy - wy * ux) / denom
        t[(t < 0.0) | (s < 0.0) | (s > 1.0) | np.isnan(t)] = np.inf
        np.minimum(ranges, t.min(axis=1), out=ranges)
    if len(c):
        fx = c[None, :, 0] - origins[:, 0:1]
        fy = c[None, :, 1] - origins[:, 1:2]
        b = fx * directions[:, 0:1] + fy * directions[:, 1:2]
        q = fx * fx + fy * fy - r[None, :] ** 2
        disc = b * b - q
        near = b - np.sqrt(np.maximum(disc, 0.0))
        t = np.where((disc >= 0.0) & (near >= 0.0), near, np.inf)
        t[q <= 0.0] = 0.0
        np.minimum(ranges, t.min(axis=1), out=ranges)
    return ranges



def _brute_edge_distances(field, points):
    wx = points[:, None, 0] - field._a[None, :, 0]
    wy = points[:, None, 1] - field._a[None, :, 1]
    dx, dy = field._d[None, :, 0], field._d[None, :, 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.clip((wx * dx + wy * dy) / field._dd[None, :], 0.0, 1.0)
    s = np.nan_to_num(s)
    return np.hypot(wx - s * dx, wy - s * dy)


def _brute_signed_distances(field, points):
    """Every point against every edge and disk at once."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    outside = np.full(len(points), np.inf)
    inside = np.zeros(len(points), dtype=bool)
    depth = np.full(len(points), np.inf)
    if len(field._a):
        nearest = _brute_edge_distances(field, points).min(axis=1)
        outside = nearest.copy()
        ay = field._a[None, :, 1]
        by = ay + field._d[None, :, 1]
        py = points[:, 1:2]
        straddles = (ay > py) != (by > py)
        with np.errstate(divide="ignore", invalid="ignore"):
            x_cross = field._a[None, :, 0] + (py - ay) * (
                field._d[None, :, 0] / field._d[None, :, 1])
        crossings = (straddles & (points[:, 0:1] < x_cross)).astype(int)
        counts = np.add.reduceat(crossings, field._first_edges, axis=1)
        in_polygon = (counts % 2 == 1).any(axis=1)
        inside |= in_polygon
        depth = np.where(in_polygon, nearest, depth)
    if len(field._c):
        gap = np.hypot(points[:, None, 0] - field._c[None, :, 0],
                       points[:, None, 1] - field._c[None, :, 1]) - (
                           field._r[None, :])
        outside = np.minimum(outside, gap.min(axis=1))
        in_disk = gap.min(axis=1) < 0.0
        depth = np.where(in_disk, np.minimum(depth, -gap.min(axis=1)), depth)
        inside |= in_disk
    return np.where(inside, -depth, outside)


def _brute_cell_sets(field, point, reach):
    """The old dense grid's candidate set for the cell holding ``point``:
    every edge and disk within reach + half a diagonal of its centre."""
    cell = ObstacleField._GRID_CELL
    u0, v0, _, _ = field.bounds()
    origin = (u0 - reach - cell, v0 - reach - cell)
    key = (math.floor((point[0] - origin[0]) / cell),
           math.floor((point[1] - origin[1]) / cell))
    center = np.array([[origin[0] + (key[0] + 0.5) * cell,
                        origin[1] + (key[1] + 0.5) * cell]])
    slack = reach + cell * math.sqrt(0.5) + 1e-9
    edges = (np.flatnonzero(_brute_edge_distances(field, center)[0] <= slack)
             if len(field._a) else np.zeros(0, np.intp))
    disks = np.flatnonzero(np.hypot(center[0, 0] - field._c[:, 0],
                                    center[0, 1] - field._c[:, 1])
                           - field._r <= slack)
    return edges, disks


def _brute_ring(field, sonar, pose):
    """The compiled cast against every edge and disk of the world."""
    ring = SonarRing(obstacles=[], sonar=sonar)
    g = ring._geometry
    everything = NearbyObstacles(field, np.arange(len(field._a)),
                                 np.arange(len(field._c)))
    out = np.empty(len(g.ray_offsets))
    cast_body_rays(pose[0], pose[1], math.cos(pose[2]), math.sin(pose[2]),
                   g.origin_x, g.origin_y, g.dir_x, g.dir_y,
                   everything.start_x, everything.start_y,
                   everything.span_x, everything.span_y,
                   everything.center_x, everything.center_y,
                   everything.radius_sq, sonar.max_range, out)
    return g.beam_ranges(out), out, g


WORLDS = [(7, 40, 12.0, (0.0, 0.0)), (11, 150, 30.0, (0.0, 0.0)),
          (13, 60, 15.0, (2.5e5, -7.5e5))]


@pytest.mark.parametrize("seed,count,extent,offset", WORLDS)
def test_sonar_ranges_equal_brute_force(seed, count, extent, offset):
    rng = np.random.default_rng(seed)
    obstacles = _random_world(rng, count, extent, offset)
    sonar = SonarParams()
    ring = SonarRing(obstacles=obstacles, sonar=sonar)
    field = ring.obstacle_field
    poses = np.c_[np.asarray(offset) + rng.uniform(-extent / 2 - 2,
                                                   extent / 2 + 2, (600, 2)),
                  rng.uniform(-math.pi, math.pi, 600)]
    echoes = 0
    for pose in poses:
        expected, rays, g = _brute_ring(field, sonar, pose)
        got = ring.measure(pose)
        np.testing.assert_array_equal(got, expected)
        echoes += int((got < sonar.max_range).sum())
        # And the NumPy cast (independent arithmetic) agrees closely.
        origins, directions = g.rays(pose)
        reference = _numpy_cast(field, origins, directions, sonar.max_range)
        np.testing.assert_allclose(rays, reference, atol=1e-9)
    assert echoes > 100  # the poses do meet obstacles


@pytest.mark.parametrize("seed,count,extent,offset", WORLDS)
def test_cell_sets_equal_the_dense_grid(seed, count, extent, offset):
    rng = np.random.default_rng(seed)
    field = ObstacleField(_random_world(rng, count, extent, offset))
    reach = SonarParams().mount_radius + SonarParams().max_range
    nonempty = 0
    for point in np.asarray(offset) + rng.uniform(-extent / 2 - 3,
                                                  extent / 2 + 3, (400, 2)):
        edges, disks = _brute_cell_sets(field, point, reach)
        found = field.candidates_near(point, reach)
        if found is None:
            assert not len(edges) and not len(disks)
            continue
        nonempty += 1
        np.testing.assert_array_equal(found.edges, edges)
        np.testing.assert_array_equal(found.disks, disks)
    assert nonempty > 100


@pytest.mark.parametrize("seed,count,extent,offset", WORLDS)
def test_signed_distances_equal_brute_force(seed, count, extent, offset,
                                            monkeypatch):
    rng = np.random.default_rng(seed)
    field = ObstacleField(_random_world(rng, count, extent, offset))
    points = np.asarray(offset) + rng.uniform(-extent / 2 - 3, extent / 2 + 3,
                                              (3000, 2))
    # Points exactly on vertices and edge midpoints: the boundary cases of
    # the crossing test.
    points = np.vstack((points, field._a[:200], field._a[:200]
                        + 0.5 * field._d[:200]))
    expected = _brute_signed_distances(field, points)
    assert (expected < 0).sum() > 50 and (expected > 0).sum() > 50
    np.testing.assert_array_equal(field.signed_distances(points), expected)
    # The dense path (small worlds), forced on this one, in small chunks.
    monkeypatch.setattr(ObstacleField, "_DENSE_MAX", 10 ** 9)
    monkeypatch.setattr(ObstacleField, "_DENSE_ELEMENTS", 5000)
    np.testing.assert_array_equal(field.signed_distances(points), expected)
    # The tree path (large worlds), forced on this one, in small chunks,
    # with search radii such that none, some or most points need the last
    # search.
    monkeypatch.setattr(ObstacleField, "_DENSE_MAX", -1)
    monkeypatch.setattr(ObstacleField, "_TREE_CHUNK", 97)
    monkeypatch.setattr(ObstacleField, "_PAIR_EDGES", 13)
    monkeypatch.setattr(geometry, "_FAR_CHUNK", 7)
    for radii in ((), (0.0,), (0.3,), (1.0, 4.0), (1.0, 4.0, 16.0)):
        monkeypatch.setattr(geometry, "_RADII", radii)
        np.testing.assert_array_equal(field.signed_distances(points),
                                      expected)


def test_signed_distances_of_circles_only_and_polygons_only(monkeypatch):
    rng = np.random.default_rng(3)
    world = _random_world(rng, 90, 20.0)
    points = rng.uniform(-12, 12, (2000, 2))
    monkeypatch.setattr(ObstacleField, "_DENSE_MAX", -1)
    monkeypatch.setattr(geometry, "_RADII", (0.3,))
    monkeypatch.setattr(geometry, "_FAR_CHUNK", 7)
    for subset in ([o for o in world if isinstance(o, Circle)],
                   [o for o in world if not isinstance(o, Circle)], []):
        field = ObstacleField(subset)
        np.testing.assert_array_equal(field.signed_distances(points),
                                      _brute_signed_distances(field, points))


def _peak_mib(function):
    tracemalloc.start()
    try:
        function()
        return tracemalloc.get_traced_memory()[1] / 2 ** 20
    finally:
        tracemalloc.stop()


def test_memory_grows_with_obstacles_not_with_area():
    # Ten boxes 1e6 m apart: the old dense grid asked for 116 TiB.
    obstacles = [Box(center=[1e6 * (i % 4), 1e6 * (i // 4)], size=[1.0, 2.0])
                 for i in range(10)]
    reach = SonarParams().mount_radius + SonarParams().max_range

    def use():
        field = ObstacleField(obstacles)
        # Across the four boxes of the first row, 6 m each, through them.
        path = np.vstack([np.c_[np.linspace(x - 3.0, x + 3.0, 5000),
                                np.full(5000, 0.5)]
                          for x in (0.0, 1e6, 2e6, 3e6)])
        for point in path[::10]:
            field.candidates_near(point, reach)
        distances = field.signed_distances(path)
        assert (distances < 0.0).sum() > 4 * 500
        trees = field._tree_index()
        assert len(trees.edges) == 40 and len(trees.polygons) == 10
        # Only the cells visited are kept: 24 along each 6 m.
        _, _, cells = field._grids[reach]
        assert len(cells) <= 4 * 26

    assert _peak_mib(use) < 20.0


def test_cell_cache_is_bounded(monkeypatch):
    monkeypatch.setattr(ObstacleField, "_CELL_CACHE", 50)
    field = ObstacleField([Circle(center=[0.0, 0.0], radius=1.0)])
    for x in np.linspace(-5, 5, 400):
        found = field.candidates_near((x, 0.3), 1.0)
        _, disks = _brute_cell_sets(field, (x, 0.3), 1.0)
        assert (found is None) == (not len(disks))
    assert len(field._grids[1.0][2]) <= 50


def test_a_run_among_far_apart_obstacles():
    # Issue 9: boxes 1 km apart took 55 s and 3.7 GB before a 0.4 s run;
    # 1e6 m apart asked for 116 TiB. Now an honest outcome, in a few MB.
    import drake_adaptive as da
    scenario = Scenario(
        name="far_apart", starts=[[0.0, 0.0, 0.0]], goal=[2.0, 0.0],
        obstacles=[Box(center=[1.0, 0.6], size=[0.4, 0.4]),
                   Box(center=[1e3, 1e3], size=[0.4, 0.4]),
                   Circle(center=[-1e6, 1e6], radius=0.5)],
        t_max=200.0)
    results = []
    assert _peak_mib(lambda: results.append(da.simulate(scenario))) < 50.0
    assert results[0].outcome == "reached", results[0].reason
