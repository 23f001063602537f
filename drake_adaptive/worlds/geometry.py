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

OBSTACLE_TYPES: dict[str, type] = {
    f"!{kind.__name__}": kind for kind in typing.get_args(Obstacle)}
"""The scenario file's obstacle tags and their classes, in the order of
:data:`Obstacle` (Drake reads an untagged obstacle as the first)."""

OBSTACLE_TAGS_TEXT = ", ".join(list(OBSTACLE_TYPES)[:-1]) + (
    f" or {list(OBSTACLE_TYPES)[-1]}")
"""``!Polygon, !Circle or !Box``, for messages."""

OBSTACLE_HEIGHT = 0.5
"""How tall (m) an obstacle is when a planar world is extruded into 3D
(SceneGraph/SDFormat worlds, figures in 3D): above the robot body and the
sonar plane, so that every sonar sees every obstacle."""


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


def _orientations(a, b, points) -> np.ndarray:
    """Sign (-1, 0, 1) of the turn a -> b -> each of ``points``, with 1e-12
    as zero."""
    value = ((b[0] - a[0]) * (points[..., 1] - a[1])
             - (b[1] - a[1]) * (points[..., 0] - a[0]))
    return np.where(np.abs(value) < 1e-12, 0, np.sign(value))


def _within(a, b, points) -> np.ndarray:
    """Whether each of ``points`` lies in the bounding box of segment ab
    (1e-12 slack): with a zero orientation, on the segment."""
    return ((np.minimum(a[..., 0], b[..., 0]) - 1e-12 <= points[..., 0])
            & (points[..., 0] <= np.maximum(a[..., 0], b[..., 0]) + 1e-12)
            & (np.minimum(a[..., 1], b[..., 1]) - 1e-12 <= points[..., 1])
            & (points[..., 1] <= np.maximum(a[..., 1], b[..., 1]) + 1e-12))


def polygon_problem(vertices) -> typing.Optional[str]:
    """Why ``vertices`` is not a simple polygon, or None: fewer than three
    vertices, two neighbours that coincide, two edges that are not
    neighbours sharing a point (touching counts), or zero area. The first
    problem found is reported, edges in order of their first vertex.

    Each edge is tested against all later ones at once (NumPy), so a
    1,000-vertex polygon takes milliseconds rather than seconds."""
    n = len(vertices)
    if n < 3:
        return f"a polygon needs at least 3 vertices, got {n}"
    p = np.asarray(vertices, dtype=float)
    q = np.roll(p, -1, axis=0)  # Edge k runs p[k] -> q[k].
    same = np.flatnonzero((p[:, 0] == q[:, 0]) & (p[:, 1] == q[:, 1]))
    if same.size:
        k = int(same[0])
        return f"vertices {k} and {(k + 1) % n} coincide"
    for i in range(n - 2):
        # Later edges that are not neighbours of edge i.
        j = np.arange(i + 2, n - 1 if i == 0 else n)
        if j.size == 0:
            continue
        r, s = p[j], q[j]
        o1, o2 = _orientations(p[i], q[i], r), _orientations(p[i], q[i], s)
        o3 = _orientations_many(r, s, p[i])
        o4 = _orientations_many(r, s, q[i])
        cross_ = (o1 != o2) & (o3 != o4)
        touch = (((o1 == 0) & _within(p[i], q[i], r))
                 | ((o2 == 0) & _within(p[i], q[i], s))
                 | ((o3 == 0) & _within(r, s, p[i][None, :]))
                 | ((o4 == 0) & _within(r, s, q[i][None, :])))
        hit = np.flatnonzero(cross_ | touch)
        if hit.size:
            k = int(j[hit[0]])
            return (f"edges {i} ({i}->{(i + 1) % n}) and {k} "
                    f"({k}->{(k + 1) % n}) cross: the polygon must be "
                    "simple")
    if abs(signed_area(vertices)) < 1e-12:
        return "the polygon has zero area"
    return None


def _orientations_many(a, b, point) -> np.ndarray:
    """Sign of the turn a[k] -> b[k] -> ``point`` for each k."""
    value = ((b[:, 0] - a[:, 0]) * (point[1] - a[:, 1])
             - (b[:, 1] - a[:, 1]) * (point[0] - a[:, 0]))
    return np.where(np.abs(value) < 1e-12, 0, np.sign(value))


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

    def cast_rays(self, origins: np.ndarray, directions: np.ndarray,
                  max_range: float, candidates=None) -> np.ndarray:
        """Distance along each ray to the first obstacle boundary, capped at
        ``max_range``. ``origins`` and ``directions`` (unit) are (K, 2). A ray
        that starts inside a disk reads 0. ``candidates`` (from
        :meth:`candidates_near`) limits the search to nearby obstacles."""
        ranges = np.full(len(origins), float(max_range))
        if candidates is None:
            a, d, c, r = self._a, self._d, self._c, self._r
        else:
            edges, disks = candidates
            a, d = self._a[edges], self._d[edges]
            c, r = self._c[disks], self._r[disks]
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
