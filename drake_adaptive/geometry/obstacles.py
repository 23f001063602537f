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
import shapely

from drake_adaptive.params import (
    argument_error, finite_real, is_real, is_sequence)


@dataclasses.dataclass
class Polygon:
    """A simple polygon, vertices in order (either winding), metres."""

    vertices: list[list[float]] = dataclasses.field(default_factory=list)

    def __post_init__(self):
        if not is_sequence(self.vertices):
            raise argument_error("Polygon", "vertices", _VERTICES,
                                 self.vertices)
        for k, vertex in enumerate(self.vertices):
            _check_point("Polygon", f"vertices[{k}]", vertex)


@dataclasses.dataclass
class Circle:
    """A disk: centre [u, v] and radius, metres."""

    center: list[float] = dataclasses.field(default_factory=lambda: [0., 0.])
    radius: float = 0.0

    def __post_init__(self):
        _check_point("Circle", "center", self.center)
        _check_length("Circle", "radius", self.radius)


@dataclasses.dataclass
class Box:
    """A rectangle: centre [u, v], size [length, width] (m) along its own
    axes, turned by ``angle`` (rad, CCW) about its centre."""

    center: list[float] = dataclasses.field(default_factory=lambda: [0., 0.])
    size: list[float] = dataclasses.field(default_factory=lambda: [0., 0.])
    angle: float = 0.0

    def __post_init__(self):
        _check_point("Box", "center", self.center)
        if not is_sequence(self.size) or len(self.size) != 2:
            raise argument_error("Box", "size", "[length, width] (2 numbers "
                                 "of metres)", self.size, TypeError if not
                                 is_sequence(self.size) else ValueError)
        for k, side in enumerate(self.size):
            _check_length("Box", f"size[{k}]", side)
        if not is_real(self.angle):
            raise argument_error("Box", "angle", "a number (rad)", self.angle)
        if not finite_real(self.angle):
            raise argument_error("Box", "angle", "a finite number (rad)",
                                 self.angle, ValueError)


# **Choice (checked at construction).** A Python caller's obstacle is
# checked for what no later step can make sense of — text for numbers, a
# point that is not two numbers, NaN, a negative size — and nothing more:
# the defaults (a zero-size obstacle, which the scenario checks refuse)
# pass, and so do huge integers, which ``validate_scenario`` reports as
# it reports them from a file. A scenario file's obstacles are filled in
# after construction and checked by the file's rules.
_POINT = "[u, v] (2 finite numbers of metres)"
_VERTICES = "a list of [u, v] points"


def _check_point(owner: str, argument: str, point) -> None:
    if not is_sequence(point) or not all(is_real(x) for x in point):
        raise argument_error(owner, argument, _POINT, point)
    if len(point) != 2 or not all(map(finite_real, point)):
        raise argument_error(owner, argument, _POINT, point, ValueError)


def _check_length(owner: str, argument: str, length) -> None:
    if not is_real(length):
        raise argument_error(owner, argument, "a number of metres", length)
    if not (finite_real(length) and length >= 0):
        raise argument_error(owner, argument, "a finite number >= 0",
                             length, ValueError)


Obstacle = typing.Union[Polygon, Circle, Box]

OBSTACLE_CLASSES = typing.get_args(Obstacle)

OBSTACLE_TYPES: dict[str, type] = {
    f"!{kind.__name__}": kind for kind in typing.get_args(Obstacle)}
"""The scenario file's obstacle tags and their classes, in the order of
:data:`Obstacle` (Drake reads an untagged obstacle as the first)."""



def check_obstacles(owner: str, obstacles, argument: str = "obstacles"
                    ) -> tuple:
    """``obstacles`` as a tuple (a generator is read once), each a
    Circle, Box or Polygon (``TypeError`` naming the first that is not)."""
    if not is_sequence(obstacles) and not hasattr(obstacles, "__next__"):
        raise argument_error(owner, argument, "a sequence of Circle, Box "
                             "or Polygon", obstacles)
    obstacles = tuple(obstacles)
    for k, obstacle in enumerate(obstacles):
        if not isinstance(obstacle, OBSTACLE_CLASSES):
            raise argument_error(owner, f"{argument}[{k}]",
                                 "a Circle, Box or Polygon", obstacle)
    return obstacles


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


def _turns(a, b, c) -> np.ndarray:
    """Sign (-1, 0, 1) of each turn a -> b -> c (arrays of points that
    broadcast, coordinates on the last axis), with 1e-12 as zero."""
    value = ((b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1])
             - (b[..., 1] - a[..., 1]) * (c[..., 0] - a[..., 0]))
    return np.where(np.abs(value) < 1e-12, 0, np.sign(value))


def _within(a, b, points) -> np.ndarray:
    """Whether each of ``points`` lies in the bounding box of segment ab
    (1e-12 slack): with a zero orientation, on the segment."""
    return ((np.minimum(a[..., 0], b[..., 0]) - 1e-12 <= points[..., 0])
            & (points[..., 0] <= np.maximum(a[..., 0], b[..., 0]) + 1e-12)
            & (np.minimum(a[..., 1], b[..., 1]) - 1e-12 <= points[..., 1])
            & (points[..., 1] <= np.maximum(a[..., 1], b[..., 1]) + 1e-12))


_PAIR_BLOCK = 1 << 15
"""Edge pairs tested at once by :func:`polygon_problem` (a few MB of
temporaries)."""


def polygon_problem(vertices) -> typing.Optional[str]:
    """Why ``vertices`` is not a simple polygon, or None: fewer than three
    vertices, two neighbours that coincide, two edges that are not
    neighbours sharing a point (touching counts), or zero area. The first
    problem found is reported, edges in order of their first vertex.

    Blocks of edges are tested against all later ones at once (NumPy), so
    a 1,000-vertex polygon takes milliseconds rather than seconds."""
    n = len(vertices)
    if n < 3:
        return f"a polygon needs at least 3 vertices, got {n}"
    p = np.asarray(vertices, dtype=float)
    q = np.roll(p, -1, axis=0)  # Edge k runs p[k] -> q[k].
    same = np.flatnonzero((p[:, 0] == q[:, 0]) & (p[:, 1] == q[:, 1]))
    if same.size:
        k = int(same[0])
        return f"vertices {k} and {(k + 1) % n} coincide"
    # Edge i against each later edge k that is not its neighbour, a block
    # of rows i at a time (at most _PAIR_BLOCK pairs): the same
    # element-wise arithmetic as one edge at a time, and the first pair hit
    # in row order is the one reported, but a few NumPy calls per block
    # rather than a dozen per edge (7,445 polygons of 31 vertices took 33 s
    # of CPU one edge at a time).
    k = np.arange(n)
    rows = max(1, _PAIR_BLOCK // n)
    for first in range(0, n - 2, rows):
        i = np.arange(first, min(first + rows, n - 2))[:, None]
        valid = (k[None, :] >= i + 2) & ((i != 0) | (k[None, :] < n - 1))
        a, b = p[i[:, 0]][:, None, :], q[i[:, 0]][:, None, :]
        r, s = p[None, :, :], q[None, :, :]
        o1, o2 = _turns(a, b, r), _turns(a, b, s)
        o3, o4 = _turns(r, s, a), _turns(r, s, b)
        cross_ = (o1 != o2) & (o3 != o4)
        touch = (((o1 == 0) & _within(a, b, r))
                 | ((o2 == 0) & _within(a, b, s))
                 | ((o3 == 0) & _within(r, s, a))
                 | ((o4 == 0) & _within(r, s, b)))
        hit = np.flatnonzero(valid & (cross_ | touch))
        if hit.size:
            row, col = divmod(int(hit[0]), n)
            e, f = first + row, col
            return (f"edges {e} ({e}->{(e + 1) % n}) and {f} "
                    f"({f}->{(f + 1) % n}) cross: the polygon must be "
                    "simple")
    if abs(signed_area(vertices)) < 1e-12:
        return "the polygon has zero area"
    return None


def as_polygon_or_circle(obstacle: Obstacle) -> Obstacle:
    """Boxes become polygons; polygons and circles are returned as given."""
    if isinstance(obstacle, Box):
        return Polygon(vertices=box_vertices(obstacle))
    return obstacle


class ObstacleField:
    """Stationary obstacles compiled for fast ray and distance queries.

    Memory and build time grow with the number of obstacle edges and disks,
    never with the world's extent: the broad phase is a bounding-volume tree
    (``shapely.STRtree``, built on first use) and the sonar's per-cell
    candidate sets (:meth:`candidates_near`) are computed when a cell is
    first visited, not for the whole world up front. Every query keeps the
    exact arithmetic of the brute-force one (the broad phase only discards
    what provably cannot be the answer), so results are the same to the
    bit whatever the world's size.
    """

    _DENSE_MAX = 128
    """:meth:`signed_distances` compares every point with every edge and
    disk in worlds of at most this many (the paper's have 16-29), faster
    there than the tree (measured crossover: ~130); in larger worlds, per
    chunk of points, only the pairs the tree finds."""
    _DENSE_ELEMENTS = 1 << 16
    """Entries of the (points × elements) arrays of the dense path."""
    _TREE_CHUNK = 4096
    _CELL_CACHE = 1 << 16
    """Cells kept per reach before the cache starts afresh (a long run
    visits a few thousand)."""

    def __init__(self, obstacles: typing.Sequence[Obstacle] = ()):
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
            self.polygons.append(
                np.asarray(shape.vertices, dtype=float).reshape(-1, 2))
        # Edge k of a polygon runs from its vertex k to vertex k + 1.
        sizes = [len(p) for p in self.polygons]
        self._sizes = np.asarray(sizes, dtype=np.intp)
        self._owner = np.repeat(np.arange(len(sizes), dtype=np.intp),
                                self._sizes)
        if self.polygons:
            self._a = np.concatenate(self.polygons).reshape(-1, 2)
            ends = np.concatenate([np.roll(p, -1, axis=0)
                                   for p in self.polygons]).reshape(-1, 2)
        else:
            self._a = ends = np.zeros((0, 2))
        self._d = ends - self._a
        self._dd = np.einsum("ij,ij->i", self._d, self._d)
        self._c = np.asarray(centers, dtype=float).reshape(-1, 2)
        self._r = np.asarray(radii, dtype=float)
        self._num_polygons = len(self.polygons)
        self._first_edges = np.concatenate(
            ([0], np.cumsum(sizes)[:-1])).astype(np.intp) if sizes else (
                np.zeros(0, np.intp))
        self._grids = {}
        # Built now (linear in the obstacles), not inside a simulated tick.
        self._trees = _Trees(self)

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

    # -- the sonar's broad phase ------------------------------------------

    _GRID_CELL = 0.25

    def candidates_near(self, point, reach: float):
        """The obstacles that may lie within ``reach`` of ``point``: a
        superset, as a :class:`NearbyObstacles`, or None when nothing is in
        reach.

        The plane is cut into square cells of ``_GRID_CELL``; a cell's set
        holds everything within ``reach`` + half the cell's diagonal of its
        centre (so within ``reach`` of any point of the cell). Sets are found
        in the tree when a cell is first asked for and kept, so a control
        tick is a dictionary look-up and the memory grows with the cells a
        run visits, not with the world's area. Safe from several threads:
        two may compute the same cell, and either's (equal) set is kept."""
        grid = self._grids.get(reach)
        if grid is None:
            grid = self._grids[reach] = self._new_grid(reach)
        origin, cell, cells = grid
        key = (int(math.floor((point[0] - origin[0]) / cell)),
               int(math.floor((point[1] - origin[1]) / cell)))
        try:
            return cells[key]
        except KeyError:
            pass
        if len(cells) >= self._CELL_CACHE:
            cells.clear()
        found = cells[key] = self._cell_candidates(origin, cell, key, reach)
        return found

    def _new_grid(self, reach: float):
        # The origin is the corner of the old dense grid, so that cells (and
        # so candidate sets) are the ones it had.
        cell = self._GRID_CELL
        u0, v0, _, _ = self.bounds()
        return (u0 - reach - cell, v0 - reach - cell), cell, {}

    def _cell_candidates(self, origin, cell, key, reach):
        center = np.array([[origin[0] + (key[0] + 0.5) * cell,
                            origin[1] + (key[1] + 0.5) * cell]])
        slack = reach + cell * math.sqrt(0.5) + 1e-9
        edges = disks = np.zeros(0, np.intp)
        if self.empty:
            return None
        trees = self._tree_index()
        # Whatever is within slack has its box within this square.
        square = _boxes(center, slack + self._margin(center))[0]
        if len(self._a):
            edges = np.sort(trees.edges.query(square))
            edges = edges[self._edge_distances(center, edges)[0] <= slack]
        if len(self._c):
            disks = np.sort(trees.disks.query(square))
            gap = np.hypot(center[0, 0] - self._c[disks, 0],
                           center[0, 1] - self._c[disks, 1]) - self._r[disks]
            disks = disks[gap <= slack]
        if not len(edges) and not len(disks):
            return None
        return NearbyObstacles(self, edges, disks)

    # -- exact distances ----------------------------------------------------

    def _tree_index(self) -> "_Trees":
        if self._trees is None:
            self._trees = _Trees(self)
        return self._trees

    def _margin(self, points) -> float:
        """Slack (m) added to the tree's distances so that GEOS's rounding
        never drops what this module's own arithmetic keeps."""
        scale = max(float(np.abs(points).max(initial=0.0)),
                    self._tree_index().scale)
        return 1e-9 * (1.0 + scale)

    def _edge_distances(self, points: np.ndarray, edges=None) -> np.ndarray:
        """(N, E) distances from each point to each polygon edge (to the
        edges indexed by ``edges`` when given)."""
        a, d, dd = self._a, self._d, self._dd
        if edges is not None:
            a, d, dd = a[edges], d[edges], dd[edges]
        return _point_segment_distances(points[:, None, 0], points[:, None, 1],
                                        a[None, :], d[None, :], dd[None, :])

    def signed_distances(self, points) -> np.ndarray:
        """Distance from each row of ``points`` (N, 2) to the nearest
        obstacle; negative for a point inside one (then the depth).

        Memory is bounded whatever N and the number of obstacles: small
        worlds are computed densely in chunks of points, large ones from the
        (point, element) pairs the tree finds around each point. Both give
        the same bits."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        out = np.full(len(points), np.inf)
        elements = len(self._a) + len(self._c)
        if not elements:
            return out
        if elements <= self._DENSE_MAX:
            chunk, method = max(1, self._DENSE_ELEMENTS // elements), (
                self._signed_distances_dense)
        else:
            chunk, method = self._TREE_CHUNK, self._signed_distances_tree
        for lo in range(0, len(points), chunk):
            out[lo:lo + chunk] = method(points[lo:lo + chunk])
        return out

    def _signed_distances_dense(self, points) -> np.ndarray:
        outside = np.full(len(points), np.inf)
        inside = np.zeros(len(points), dtype=bool)
        depth = np.full(len(points), np.inf)
        if len(self._a):
            edge = self._edge_distances(points)
            nearest = edge.min(axis=1)
            outside = nearest.copy()
            # Crossing-number test, one count per polygon.
            crossings = _crossings(points[:, None, 0], points[:, None, 1],
                                   self._a[None, :], self._d[None, :])
            counts = np.add.reduceat(crossings.astype(int), self._first_edges,
                                     axis=1)
            in_polygon = (counts % 2 == 1).any(axis=1)
            inside |= in_polygon
            depth = np.where(in_polygon, nearest, depth)
        if len(self._c):
            gap = _disk_gaps(points[:, None, 0], points[:, None, 1],
                             self._c[None, :], self._r[None, :]).min(axis=1)
            outside = np.minimum(outside, gap)
            in_disk = gap < 0.0
            depth = np.where(in_disk, np.minimum(depth, -gap), depth)
            inside |= in_disk
        return np.where(inside, -depth, outside)

    def _signed_distances_tree(self, points) -> np.ndarray:
        """:meth:`_signed_distances_dense`'s result from the pairs the tree
        finds: the same per-pair arithmetic, minima over a superset of the
        minimisers."""
        trees = self._tree_index()
        margin = self._margin(points)
        n = len(points)
        outside = np.full(n, np.inf)
        inside = np.zeros(n, dtype=bool)
        depth = np.full(n, np.inf)
        if len(self._a):
            def edge_distances(pi, ei):
                return _point_segment_distances(
                    points[pi, 0], points[pi, 1], self._a[ei], self._d[ei],
                    self._dd[ei])

            def edge_bound(far):
                # The nearest edge in GEOS's arithmetic bounds ours.
                _, bound = trees.edges.query_nearest(
                    shapely.points(points[far]), return_distance=True,
                    all_matches=False)
                return bound

            nearest = _nearest(trees.edges, points, margin, edge_distances,
                               edge_bound)
            outside = nearest.copy()
            in_polygon = self._in_polygons(points, trees)
            inside |= in_polygon
            depth = np.where(in_polygon, nearest, depth)
        if len(self._c):
            def disk_gaps(pi, ci):
                return _disk_gaps(points[pi, 0], points[pi, 1], self._c[ci],
                                  self._r[ci])

            def disk_bound(far):
                # Any disk's gap bounds the nearest gap; a disk whose gap
                # is at most that has its bounding box at most that far.
                (_, k) = trees.disks.query_nearest(
                    shapely.points(points[far]), all_matches=False)
                return np.maximum(disk_gaps(far, k), 0.0)

            gap = _nearest(trees.disks, points, margin, disk_gaps, disk_bound)
            outside = np.minimum(outside, gap)
            in_disk = gap < 0.0
            depth = np.where(in_disk, np.minimum(depth, -gap), depth)
            inside |= in_disk
        return np.where(inside, -depth, outside)

    _PAIR_EDGES = 1 << 20

    def _in_polygons(self, points, trees) -> np.ndarray:
        """Crossing-number test against the polygons whose (padded) bounding
        box holds each point; outside that box the count is even anyway."""
        inside = np.zeros(len(points), dtype=bool)
        pi, gi = trees.polygons.query(shapely.points(points))
        if not len(pi):
            return inside
        sizes = self._sizes[gi]
        ends = np.cumsum(sizes)
        lo = 0
        while lo < len(pi):
            # A slice of pairs whose edges number about _PAIR_EDGES.
            hi = max(lo + 1, int(np.searchsorted(
                ends, ends[lo] - sizes[lo] + self._PAIR_EDGES, side="right")))
            p, g, size = pi[lo:hi], gi[lo:hi], sizes[lo:hi]
            offsets = np.cumsum(size) - size
            edge = (np.repeat(self._first_edges[g] - offsets, size)
                    + np.arange(int(size.sum())))
            point = np.repeat(p, size)
            crossings = _crossings(points[point, 0], points[point, 1],
                                   self._a[edge], self._d[edge])
            counts = np.add.reduceat(crossings.astype(int), offsets)
            inside[p[counts % 2 == 1]] = True
            lo = hi
        return inside

    def signed_distance(self, point) -> float:
        """:meth:`signed_distances` of one point."""
        return float(self.signed_distances(point)[0])


_RADII = (1.0, 4.0, 16.0)
"""Search radii (m) of :func:`_nearest`, tried in turn: most points asked
about (robot poses) have an obstacle within the first."""
_FAR_CHUNK = 64


def _boxes(points, half):
    """Axis-aligned squares of half-size ``half`` around ``points``."""
    return shapely.box(points[:, 0] - half, points[:, 1] - half,
                       points[:, 0] + half, points[:, 1] + half)


def _nearest(tree, points, margin, exact, bound):
    """Per row of ``points``, the least of ``exact(point rows, items)`` over
    the items of ``tree``, each of which lies within its tree geometry and
    no nearer than ``exact`` says. Envelope queries only (GEOS's own
    distances are slow): items whose box meets a square of radius R hold
    every item within R; where the best found is within R, nothing outside
    can beat it. Points with nothing within the last radius use
    ``bound(rows)``, a distance some item attains, in small chunks."""
    best = np.full(len(points), np.inf)
    todo = np.arange(len(points))
    for radius in _RADII:
        if not len(todo):
            return best
        pi, ii = tree.query(_boxes(points[todo], radius + margin))
        np.minimum.at(best, todo[pi], exact(todo[pi], ii))
        todo = todo[best[todo] > radius]
    for lo in range(0, len(todo), _FAR_CHUNK):
        far = todo[lo:lo + _FAR_CHUNK]
        pi, ii = tree.query(_boxes(points[far], bound(far) + margin))
        np.minimum.at(best, far[pi], exact(far[pi], ii))
    return best


def _point_segment_distances(px, py, a, d, dd):
    """Distances from points (px, py) to segments from ``a`` along ``d``
    (``dd`` = |d|²), broadcast elementwise. One formula for the dense and
    the tree queries, so that both give the same bits."""
    wx = px - a[..., 0]
    wy = py - a[..., 1]
    dx, dy = d[..., 0], d[..., 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.clip((wx * dx + wy * dy) / dd, 0.0, 1.0)
    s[s != s] = 0.0  # a zero-length edge: its start point
    return np.hypot(wx - s * dx, wy - s * dy)


def _crossings(px, py, a, d):
    """Whether the ray from (px, py) towards +u crosses each edge (a, d)."""
    ay = a[..., 1]
    by = ay + d[..., 1]
    straddles = (ay > py) != (by > py)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_cross = a[..., 0] + (py - ay) * (d[..., 0] / d[..., 1])
    return straddles & (px < x_cross)


def _disk_gaps(px, py, c, r):
    """Distance from points to disk boundaries, negative inside."""
    return np.hypot(px - c[..., 0], py - c[..., 1]) - r


class _Trees:
    """The broad phase of an :class:`ObstacleField`: R-trees (STR packed) of
    its edges (segments), its disks' bounding boxes and its polygons'
    bounding boxes (padded, see ``_in_polygons``). Each takes memory and
    build time linear in what it holds."""

    def __init__(self, field: ObstacleField):
        a, d = field._a, field._d
        self.scale = max(abs(b) for b in field.bounds())
        self.edges = shapely.STRtree(shapely.linestrings(
            np.stack((a, a + d), axis=1)) if len(a) else [])
        c, r = field._c, field._r
        self.disks = shapely.STRtree(shapely.box(
            c[:, 0] - r, c[:, 1] - r, c[:, 0] + r, c[:, 1] + r)
            if len(c) else [])
        if field._num_polygons:
            first, ends = field._first_edges, a
            low = np.minimum.reduceat(ends, first, axis=0)
            high = np.maximum.reduceat(ends, first, axis=0)
            pad = 1e-9 * (1.0 + np.abs(np.concatenate((low, high), axis=1))
                          .max(axis=1))
            self.polygons = shapely.STRtree(shapely.box(
                low[:, 0] - pad, low[:, 1] - pad, high[:, 0] + pad,
                high[:, 1] + pad))
        else:
            self.polygons = shapely.STRtree([])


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
