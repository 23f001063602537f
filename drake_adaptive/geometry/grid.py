"""Searches and distances on a grid of square cells (i, j), shared by the
``extended`` planner's echo map (:mod:`~drake_adaptive.planners._echo_map`,
a search every second of every run) and the reachability check
(:mod:`~drake_adaptive.worlds.reachability`, once per world and body):

- :func:`shortest_path` and :func:`shortest_length`: the one shortest-path
  search, 8-connected (steps 1 and √2 times the cost of the cell entered),
  A* with the octile heuristic towards one cell or Dijkstra towards a set;
- :func:`connected4`: the cells 4-connected to some seeds (a flood, no
  lengths: the cheaper question "is there a way at all");
- :func:`distance_to_points`: the distance transforms from every cell
  centre to the nearest of some world points, with an offset added to
  each and without (the echo map's: an echo's point and its spread),
  capped;
- :func:`clearance_to_obstacles`: the exact distance from every cell centre
  to obstacle shapes (not a transform of a grid: reachability's proofs need
  the true distance, which a grid transform misses by up to h/√2).

**Choice (numba kernels, not scipy).** ``scipy.ndimage``'s distance
transform gives the echo map's clearance bit for bit but is slower than
stamping discs round the few marked cells; ``scipy.sparse.csgraph`` has
no A* (the echo map's search is cheap because the heuristic stops it
early) and its Dijkstra on the reachability grid is slower and takes far
more memory than numba's. Only the flood would be faster in scipy, on a
check that runs once per world and is cached: not worth a dependency.
The measurements and their commands: docs/notes/2026-12-18-grid-search.md.
"""

import math

import numpy as np

from drake_adaptive.geometry._compiled import compiled
from drake_adaptive.geometry.obstacles import ObstacleField

_ROOT2 = math.sqrt(2.0)


def clearance_to_obstacles(obstacles, bounds, resolution: float,
                           reach: float):
    """Distance from each cell centre of the grid over ``bounds`` (u0, v0,
    u1, v1) to the nearest obstacle, exact up to ``reach`` (farther cells
    read +inf). Returns (clearance[nu, nv], u0, v0)."""
    u0, v0, u1, v1 = bounds
    nu = int(math.ceil((u1 - u0) / resolution))
    nv = int(math.ceil((v1 - v0) / resolution))
    clearance = np.full((nu, nv), np.inf)
    for obstacle in obstacles:
        field = ObstacleField([obstacle])
        a0, b0, a1, b1 = field.bounds()
        # Only the cells within reach of the obstacle's box can matter.
        i0 = max(0, int(math.floor((a0 - reach - u0) / resolution)))
        j0 = max(0, int(math.floor((b0 - reach - v0) / resolution)))
        i1 = min(nu, int(math.ceil((a1 + reach - u0) / resolution)) + 1)
        j1 = min(nv, int(math.ceil((b1 + reach - v0) / resolution)) + 1)
        if i0 >= i1 or j0 >= j1:
            continue
        iu, iv = np.meshgrid(np.arange(i0, i1), np.arange(j0, j1),
                             indexing="ij")
        points = np.column_stack((u0 + (iu.ravel() + 0.5) * resolution,
                                  v0 + (iv.ravel() + 0.5) * resolution))
        d = field.signed_distances(points).reshape(iu.shape)
        np.minimum(clearance[i0:i1, j0:j1], d, out=clearance[i0:i1, j0:j1])
    return clearance, u0, v0


@compiled
def connected4(free, seeds_i, seeds_j):
    """The cells 4-connected to the seeds through ``free`` cells (a free
    seed is its own first cell; a seed that is not free is none)."""
    nu, nv = free.shape
    seen = np.zeros((nu, nv), dtype=np.bool_)
    stack = []
    for k in range(len(seeds_i)):
        i, j = seeds_i[k], seeds_j[k]
        if free[i, j] and not seen[i, j]:
            seen[i, j] = True
            stack.append((i, j))
    while stack:
        i, j = stack.pop()
        for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            a, b = i + di, j + dj
            if 0 <= a < nu and 0 <= b < nv and free[a, b] and not seen[a, b]:
                seen[a, b] = True
                stack.append((a, b))
    return seen


@compiled
def _grown(keys, vals):
    """The heap's arrays at twice the room (the search pushes a cell each
    time its cost falls, so the count is not known in advance)."""
    size = keys.shape[0]
    grown_keys = np.empty(2 * size + 8)
    grown_vals = np.empty(2 * size + 8, np.int64)
    grown_keys[:size] = keys
    grown_vals[:size] = vals
    return grown_keys, grown_vals


@compiled
def _heap_push(keys, vals, size, key, val):
    """Pushes (key, val) on the binary min-heap of the first ``size``
    entries (room for one more assumed). Returns the new size."""
    k = size
    keys[k] = key
    vals[k] = val
    while k > 0:
        parent = (k - 1) // 2
        if keys[parent] <= keys[k]:
            break
        keys[parent], keys[k] = keys[k], keys[parent]
        vals[parent], vals[k] = vals[k], vals[parent]
        k = parent
    return size + 1


@compiled
def _heap_pop(keys, vals, size):
    val = vals[0]
    size -= 1
    keys[0] = keys[size]
    vals[0] = vals[size]
    k = 0
    while True:
        left = 2 * k + 1
        if left >= size:
            break
        child = left
        if left + 1 < size and keys[left + 1] < keys[left]:
            child = left + 1
        if keys[k] <= keys[child]:
            break
        keys[k], keys[child] = keys[child], keys[k]
        vals[k], vals[child] = vals[child], vals[k]
        k = child
    return val, size


_FULL = -2
"""What :func:`_expand` returns when the heap has no room for a cell's 8
pushes."""


@compiled
def _expand(cost, goal, ti, tj, guided, cut_corners, keep_parents, g,
            parent, closed, keys, vals, size):
    """Takes cells off the heap and relaxes their neighbours until a goal
    cell is taken (returns its flat index), the heap is empty (-1) or it
    has no room for 8 more pushes (``_FULL``, nothing taken). Returns
    (that, the heap's size). The arrays stay fixed inside this loop: the
    heap is grown by the caller, as reassigning them within the loop made
    the search 20 % slower."""
    nx, ny = cost.shape
    while size > 0:
        if size + 7 > keys.shape[0]:
            return _FULL, size
        u, size = _heap_pop(keys, vals, size)
        if closed[u]:
            continue
        closed[u] = True
        ui, uj = u // ny, u % ny
        if goal[ui, uj]:
            return u, size
        for di in range(-1, 2):
            for dj in range(-1, 2):
                if di == 0 and dj == 0:
                    continue
                vi, vj = ui + di, uj + dj
                if vi < 0 or vi >= nx or vj < 0 or vj >= ny:
                    continue
                c = cost[vi, vj]
                if not c < np.inf:
                    continue
                step = 1.0
                if di != 0 and dj != 0:
                    if not cut_corners and not (
                            cost[ui + di, uj] < np.inf and
                            cost[ui, uj + dj] < np.inf):
                        continue
                    step = _ROOT2
                v = vi * ny + vj
                ng = g[u] + step * c
                if ng < g[v]:
                    g[v] = ng
                    if keep_parents:
                        parent[v] = u
                    key = ng
                    if guided:
                        ai, aj = abs(ti - vi), abs(tj - vj)
                        key = ng + (max(ai, aj) +
                                    (_ROOT2 - 1.0) * min(ai, aj))
                    size = _heap_push(keys, vals, size, key, v)
    return -1, size


@compiled
def _search(cost, seeds_i, seeds_j, goal, ti, tj, guided, cut_corners,
            keep_parents):
    """The search of :func:`shortest_path` and :func:`shortest_length`.

    Entering cell v by a step of length 1 or √2 costs that length times
    ``cost[v]`` (inf: impassable; every finite cost must be at least 1,
    which keeps the octile heuristic admissible and consistent). With
    ``guided`` the heap key is g plus the octile distance to (ti, tj) (A*),
    else g (Dijkstra). A diagonal step needs both cells beside it passable
    unless ``cut_corners``. Returns (g of the first ``goal`` cell taken
    from the heap, its flat index i·ny + j or -1, the parents (flat
    indices, -1 at seeds) when ``keep_parents``)."""
    nx, ny = cost.shape
    n = nx * ny
    g = np.full(n, np.inf)
    parent = np.full(n if keep_parents else 1, -1, np.int64)
    closed = np.zeros(n, np.bool_)
    # First room for the seeds and a frontier of twice the grid's
    # half-perimeter, grown as needed: the bound (8 pushes a cell) would be
    # 384 MB on a 5 mm BARN grid, where the heap holds a few thousand.
    keys = np.empty(2 * (nx + ny) + len(seeds_i) + 8)
    vals = np.empty(keys.shape[0], np.int64)
    size = 0
    for k in range(len(seeds_i)):
        si, sj = seeds_i[k], seeds_j[k]
        s = si * ny + sj
        if cost[si, sj] < np.inf and g[s] > 0.0:
            g[s] = 0.0
            h = 0.0
            if guided:
                ai, aj = abs(ti - si), abs(tj - sj)
                h = max(ai, aj) + (_ROOT2 - 1.0) * min(ai, aj)
            size = _heap_push(keys, vals, size, h, s)
    while True:
        end, size = _expand(cost, goal, ti, tj, guided, cut_corners,
                            keep_parents, g, parent, closed, keys, vals,
                            size)
        if end != _FULL:
            break
        keys, vals = _grown(keys, vals)
    if end < 0:
        return np.inf, -1, parent
    return g[end], end, parent


@compiled
def _walk_back(parent, end, ny):
    """The cells from the seed to ``end`` along ``parent``, (m, 2) int64."""
    count = 1
    u = end
    while parent[u] >= 0:
        u = parent[u]
        count += 1
    out = np.empty((count, 2), np.int64)
    u = end
    for k in range(count - 1, -1, -1):
        out[k, 0], out[k, 1] = u // ny, u % ny
        u = parent[u]
    return out


@compiled
def _path(cost, si, sj, gi, gj, cut_corners):
    """:func:`shortest_path` in one compiled call (a dispatch from Python
    per kernel, and the arrays built there, were most of its cost)."""
    target = np.zeros(cost.shape, np.bool_)
    target[gi, gj] = True
    seeds_i = np.full(1, si, np.int64)
    seeds_j = np.full(1, sj, np.int64)
    _, end, parent = _search(cost, seeds_i, seeds_j, target, gi, gj, True,
                             cut_corners, True)
    if end < 0:
        return np.zeros((0, 2), np.int64)
    return _walk_back(parent, end, cost.shape[1])


def shortest_path(cost: np.ndarray, start, goal, *,
                  cut_corners: bool = False) -> np.ndarray:
    """The cheapest 8-connected path from cell ``start`` to cell ``goal``
    (index pairs) on the grid of entry costs ``cost`` (see :func:`_search`;
    A*, octile heuristic). Returns its cells from start to goal as (m, 2)
    int64, empty when the goal cannot be reached or the start's own cell
    is impassable. Ties between equal keys go as the binary heap takes
    them: deterministic, and the echo map's paths depend on it."""
    return _path(cost, int(start[0]), int(start[1]), int(goal[0]),
                 int(goal[1]), bool(cut_corners))


def shortest_length(passable: np.ndarray, seeds_i, seeds_j,
                    goal: np.ndarray, *, cut_corners: bool = True) -> float:
    """The length (in cells) of the shortest 8-connected path through the
    ``passable`` cells from any passable seed cell to any ``goal`` cell
    (Dijkstra, steps 1 and √2); inf when there is none. Corners are cut
    by default: a diagonal step between two blocked cells is allowed (the
    reachability grids' clearance margin covers the segment)."""
    cost = np.where(passable, 1.0, np.inf)
    length, _, _ = _search(
        cost, np.asarray(seeds_i, np.int64), np.asarray(seeds_j, np.int64),
        np.asarray(goal, np.bool_), 0, 0, False, cut_corners, False)
    return float(length)


@compiled
def distance_to_points(points, offsets, i0, j0, nx, ny, reach, cell):
    """Two grids over the ``nx`` × ``ny`` cells whose corner cell is
    (``i0``, ``j0``), cells of side ``cell`` (m), both capped at
    ``reach``: from the centre of every cell, the least distance (m) to
    ``points`` ((n, 2) float world points) plus their ``offsets`` ((n,)
    m, ≥ 0), and the least distance to the points alone. Stamped point by
    point over the cells within ``reach`` of each: exact. One pass for
    both, as the echo map's search reads both (where an echo may be, and
    its point)."""
    with_offsets = np.full((nx, ny), reach)
    plain = np.full((nx, ny), reach)
    k = int(math.ceil(reach / cell)) + 1
    for n in range(points.shape[0]):
        x, y = points[n, 0], points[n, 1]
        ci = int(math.floor(x / cell)) - i0
        cj = int(math.floor(y / cell)) - j0
        for di in range(-k, k + 1):
            i = ci + di
            if i < 0 or i >= nx:
                continue
            dx = (i + i0 + 0.5) * cell - x
            for dj in range(-k, k + 1):
                j = cj + dj
                if j < 0 or j >= ny:
                    continue
                dy = (j + j0 + 0.5) * cell - y
                d = math.sqrt(dx * dx + dy * dy)
                if d < plain[i, j]:
                    plain[i, j] = d
                if d + offsets[n] < with_offsets[i, j]:
                    with_offsets[i, j] = d + offsets[n]
    return with_offsets, plain
