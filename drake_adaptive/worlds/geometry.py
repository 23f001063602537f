"""Planar obstacles and the exact geometry queries on them.

The obstacle classes double as the scenario file's schema (``!Polygon``,
``!Circle``, ``!Box``). :class:`ObstacleField` compiles a list of them into
arrays once, so that the per-tick queries (sonar rays, robot clearance) are a
handful of vectorised NumPy operations.
"""

import dataclasses
import math
import typing

import numpy as np


@dataclasses.dataclass
class Polygon:
    """A simple polygon, vertices in order (either winding), metres."""

    vertices: list[list[float]] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class Circle:
    """A disk: centre [u, v] and radius, metres."""

    center: list[float] = dataclasses.field(default_factory=lambda: [0., 0.])
    radius: float = 0.0


@dataclasses.dataclass
class Box:
    """A rectangle: centre [u, v], size [length, width] (m) along its own
    axes, turned by ``angle`` (rad, CCW) about its centre."""

    center: list[float] = dataclasses.field(default_factory=lambda: [0., 0.])
    size: list[float] = dataclasses.field(default_factory=lambda: [0., 0.])
    angle: float = 0.0


Obstacle = typing.Union[Polygon, Circle, Box]


def box_vertices(box: Box) -> list[list[float]]:
    """The four corners of ``box``, counterclockwise."""
    c, s = math.cos(box.angle), math.sin(box.angle)
    hx, hy = box.size[0] / 2.0, box.size[1] / 2.0
    corners = []
    for x, y in ((-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)):
        corners.append([box.center[0] + c * x - s * y,
                        box.center[1] + s * x + c * y])
    return corners


def signed_area(vertices) -> float:
    """Area of a polygon, positive when its vertices run counterclockwise."""
    points = np.asarray(vertices, dtype=float)
    x, y = points[:, 0], points[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def cross(o, a, b) -> float:
    """z of (a - o) × (b - o): positive when o, a, b turn counterclockwise."""
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def triangulate(vertices) -> list[list[int]]:
    """Ear clipping of a simple polygon (either winding): vertex indices of
    its triangles, each counterclockwise."""
    points = np.asarray(vertices, dtype=float)
    remaining = list(range(len(points)))
    if signed_area(points) < 0.0:
        remaining.reverse()
    triangles = []
    while len(remaining) > 3:
        for k in range(len(remaining)):
            i, j, m = (remaining[k - 1], remaining[k],
                       remaining[(k + 1) % len(remaining)])
            a, b, c = points[i], points[j], points[m]
            if cross(a, b, c) <= 1e-12:
                continue  # reflex or flat: not an ear
            if any(cross(a, b, points[n]) >= 0 and cross(b, c, points[n]) >= 0
                   and cross(c, a, points[n]) >= 0
                   for n in remaining if n not in (i, j, m)):
                continue
            triangles.append([i, j, m])
            del remaining[k]
            break
        else:
            raise ValueError("polygon is not simple; cannot triangulate it")
    triangles.append(remaining)
    return triangles


def as_polygon_or_circle(obstacle: Obstacle) -> Obstacle:
    """Boxes become polygons; polygons and circles are returned as given."""
    if isinstance(obstacle, Box):
        return Polygon(vertices=box_vertices(obstacle))
    return obstacle


class ObstacleField:
    """Stationary obstacles compiled for fast ray and distance queries."""

    def __init__(self, obstacles: typing.Sequence[Obstacle] = ()):
        starts, ends, owners = [], [], []
        centers, radii = [], []
        self.polygons: list[np.ndarray] = []
        self.circles: list[tuple[np.ndarray, float]] = []
        for obstacle in obstacles:
            shape = as_polygon_or_circle(obstacle)
            if isinstance(shape, Circle):
                centers.append(shape.center)
                radii.append(shape.radius)
                self.circles.append((np.asarray(shape.center, float),
                                     float(shape.radius)))
                continue
            vertices = np.asarray(shape.vertices, dtype=float)
            self.polygons.append(vertices)
            owner = len(self.polygons) - 1
            for k in range(len(vertices)):
                starts.append(vertices[k])
                ends.append(vertices[(k + 1) % len(vertices)])
                owners.append(owner)
        self._a = np.asarray(starts, dtype=float).reshape(-1, 2)
        self._d = np.asarray(ends, dtype=float).reshape(-1, 2) - self._a
        self._owner = np.asarray(owners, dtype=np.intp)
        self._dd = np.einsum("ij,ij->i", self._d, self._d)
        self._c = np.asarray(centers, dtype=float).reshape(-1, 2)
        self._r = np.asarray(radii, dtype=float)
        self._num_polygons = len(self.polygons)
        sizes = [len(p) for p in self.polygons]
        self._first_edges = np.concatenate(
            ([0], np.cumsum(sizes)[:-1])).astype(np.intp) if sizes else (
                np.zeros(0, np.intp))
        self._grids = {}

    @property
    def empty(self) -> bool:
        return len(self._a) == 0 and len(self._c) == 0

    def bounds(self) -> tuple[float, float, float, float]:
        """(u_min, v_min, u_max, v_max) of all obstacles."""
        points = [self._a]
        if len(self._c):
            points += [self._c - self._r[:, None], self._c + self._r[:, None]]
        stacked = np.vstack(points) if self._a.size or self._c.size else (
            np.zeros((1, 2)))
        return (*stacked.min(axis=0), *stacked.max(axis=0))

    def candidates_near(self, point, reach: float):
        """The obstacles that may lie within ``reach`` of ``point``: a
        superset, looked up in a grid built once per ``reach``, as a
        :class:`NearbyObstacles`. Returns None when nothing is in reach."""
        grid = self._grids.get(reach)
        if grid is None:
            grid = self._grids[reach] = self._build_grid(reach)
        origin, cell, cells = grid
        key = (int(math.floor((point[0] - origin[0]) / cell)),
               int(math.floor((point[1] - origin[1]) / cell)))
        return cells.get(key)

    _GRID_CELL = 0.25

    def _build_grid(self, reach: float):
        cell = self._GRID_CELL
        u0, v0, u1, v1 = self.bounds()
        origin = (u0 - reach - cell, v0 - reach - cell)
        nu = int(math.ceil((u1 - u0 + 2 * reach) / cell)) + 3
        nv = int(math.ceil((v1 - v0 + 2 * reach) / cell)) + 3
        iu, iv = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
        centers = np.column_stack((origin[0] + (iu.ravel() + 0.5) * cell,
                                   origin[1] + (iv.ravel() + 0.5) * cell))
        # A cell's candidates: everything within reach of some point of the
        # cell, i.e. within reach + half its diagonal of its centre.
        slack = reach + cell * math.sqrt(0.5) + 1e-9
        near_edges = self._edge_distances(centers) <= slack
        near_disks = (np.hypot(centers[:, None, 0] - self._c[None, :, 0],
                               centers[:, None, 1] - self._c[None, :, 1])
                      - self._r[None, :]) <= slack
        cells = {}
        for k in range(len(centers)):
            edges = np.flatnonzero(near_edges[k])
            disks = np.flatnonzero(near_disks[k])
            if len(edges) or len(disks):
                cells[(int(iu.ravel()[k]), int(iv.ravel()[k]))] = (
                    NearbyObstacles(self, edges, disks))
        return origin, cell, cells

    def _edge_distances(self, points: np.ndarray) -> np.ndarray:
        """(N, E) distances from each point to each polygon edge."""
        wx = points[:, None, 0] - self._a[None, :, 0]
        wy = points[:, None, 1] - self._a[None, :, 1]
        dx, dy = self._d[None, :, 0], self._d[None, :, 1]
        with np.errstate(divide="ignore", invalid="ignore"):
            s = np.clip((wx * dx + wy * dy) / self._dd[None, :], 0.0, 1.0)
        s = np.nan_to_num(s)
        return np.hypot(wx - s * dx, wy - s * dy)

    def signed_distances(self, points) -> np.ndarray:
        """Distance from each row of ``points`` (N, 2) to the nearest
        obstacle; negative for a point inside one (then the depth)."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        outside = np.full(len(points), np.inf)
        inside = np.zeros(len(points), dtype=bool)
        depth = np.full(len(points), np.inf)
        if len(self._a):
            edge = self._edge_distances(points)
            nearest = edge.min(axis=1)
            outside = nearest.copy()
            # Crossing-number test, one count per polygon.
            ay = self._a[None, :, 1]
            by = ay + self._d[None, :, 1]
            py = points[:, 1:2]
            straddles = (ay > py) != (by > py)
            with np.errstate(divide="ignore", invalid="ignore"):
                x_cross = self._a[None, :, 0] + (py - ay) * (
                    self._d[None, :, 0] / self._d[None, :, 1])
            crossings = (straddles & (points[:, 0:1] < x_cross)).astype(int)
            counts = np.add.reduceat(crossings, self._first_edges, axis=1)
            in_polygon = (counts % 2 == 1).any(axis=1)
            inside |= in_polygon
            depth = np.where(in_polygon, nearest, depth)
        if len(self._c):
            gap = np.hypot(points[:, None, 0] - self._c[None, :, 0],
                           points[:, None, 1] - self._c[None, :, 1]) - (
                               self._r[None, :])
            outside = np.minimum(outside, gap.min(axis=1))
            in_disk = gap.min(axis=1) < 0.0
            depth = np.where(in_disk, np.minimum(depth, -gap.min(axis=1)),
                             depth)
            inside |= in_disk
        return np.where(inside, -depth, outside)

    def signed_distance(self, point) -> float:
        """:meth:`signed_distances` of one point."""
        return float(self.signed_distances(point)[0])


class NearbyObstacles:
    """A subset of an :class:`ObstacleField` laid out for the compiled ray
    cast: one contiguous array per coordinate."""

    def __init__(self, field: ObstacleField, edges, disks):
        self.edges, self.disks = edges, disks
        self.start_x = np.ascontiguousarray(field._a[edges, 0])
        self.start_y = np.ascontiguousarray(field._a[edges, 1])
        self.span_x = np.ascontiguousarray(field._d[edges, 0])
        self.span_y = np.ascontiguousarray(field._d[edges, 1])
        self.center_x = np.ascontiguousarray(field._c[disks, 0])
        self.center_y = np.ascontiguousarray(field._c[disks, 1])
        self.radius_sq = np.ascontiguousarray(field._r[disks] ** 2)
