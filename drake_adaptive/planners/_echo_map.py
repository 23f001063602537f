"""The ``extended`` planner's echo map: where the sonars have seen
obstacles, and a grid path to the object through what is not known to be
blocked.

The planner sees its ports only (pose and the eight ranges), so the map is
made of what those give: the echo point of every beam with an echo
(:func:`~drake_adaptive.systems.beams.echo_points`), rounded to a cell of
``CELL``. What no beam has hit is free (the free-space assumption of the
D*/"optimistic" planners, Koenig & Likhachev 2002): the path goes where
nothing has been seen, and is searched again as the map fills.

**Choice (which echoes).** Only the point on the beam's centre line at the
reading, as the VFH baseline marks its certainty grid, kept as that point
(not its cell's centre) with how far from it the echo may have been (its
spread, :func:`echo_spread`). A sonar reports the nearest echo anywhere in
its 30° cone, so this point may lie up to 2 d sin 7.5° (0.17 m at d_e)
beside the real surface; the reactive layer (eq. 8) never relies on the
map to keep the body clear.

**The rule (blocked = surely touching, any body).** A grid cell is blocked
(no path) for a body of radius R when an echo lies within R of it
*wherever in its cone's arc the echo was*: within R − e of the echo point,
e its spread (the clearance the blocked test reads is distance + e,
``distance_to_points``). A cell within R of the point but not surely
touching may be crossed at a cost above the soft band's (the band's
linear rise carried on inside R: 3.4 times a free cell at 5 cm inside R
for R = 0.335 m), so a path takes such a gap only when the way round is
that much longer. The optimistic assumption (unknown is free) is kept for
the echo's place as for unseen cells, at a price; an echo seen again
from nearer has a smaller spread and blocks more. Why: the gaps a body
passes have a slack (half the gap less R) that shrinks as R grows, and the
spread does not: a BARN gap of five cells (0.75 m) leaves the Jackal's
0.335 m disc 4 cm a side, less than the 0.1-0.17 m an echo seen at
0.4-0.65 m may be off, so centre-line points taken as exact closed the
gaps the Jackal must pass; the map's path then ran round the outside of
the arena through walls not yet seen, or through gaps it could not pass,
and the robot looped in the start area. Costly rather than free: free,
the paper's body took far echoes' gaps that were not there. The variants
tried and their numbers: docs/planners.md, "The Jackal's disc, branch
`jackal2`".

Both values that hold the map and its plan are immutable once built, and
copy as themselves (``__deepcopy__``): Drake copies an abstract state value
with ``copy.deepcopy`` on every update (checked: ``AbstractValue.Clone`` and
``SetFrom`` both call it), so a map of thousands of cells would otherwise
be copied twice a tick.
"""

import itertools
import math

import numpy as np

from drake_adaptive.geometry._compiled import compiled as _compiled
from drake_adaptive.geometry.grid import distance_to_points, shortest_path
from drake_adaptive.planners._room import (
    WINDOW_SLACK, beams_by_angle, beams_near)
from drake_adaptive.systems.beams import (
    angles_key, body_beam_angle_list, body_beam_angles)

CELL = 0.05
"""Side (m) of a map cell: a third of a BARN cylinder's 0.15 m diameter, a
quarter of the paper's body radius."""
SOFT_ZONE = 0.75
"""Beyond the blocked radius, cells this many body radii (0.15 m at the
paper's 0.2 m) farther from an echo
still cost more to cross (up to ``SOFT_WEIGHT`` times a free cell, falling
linearly to 1): the path keeps to the middle of a gap instead of grazing
the blocked band, where eq. (8) would push the robot off it."""
SOFT_WEIGHT = 3.0
PAD = 1.0
"""The searched grid is the box round the robot, the object and every
echo cell, widened by this (m): room to plan round the outside of what
has been seen."""
ESCAPE = 0.3
"""Blocked cells within this distance (m) of the robot (or the object) may
be crossed at ``ESCAPE_COST`` per cell: a robot pressed against an
obstacle closer than the blocked radius (or an object beside a wall)
still has a path out; a path that needs a blocked cell farther than this
is no path.

**Choice (not in body radii).** How deep the robot can stand in the
blocked band is how much nearer than R its centre comes to an echo cell:
the cell's quantisation, the echo's placement and the reactive layer's
margin (d_s_min), none of which grows with the body. So this is a length,
the 0.3 m tuned at R = 0.2 (1.5 R there, unchanged). As 1.5 R it was
0.5 m on the Jackal's 0.335 m, and the path crossed gaps the body cannot
pass up to half a metre ahead, which the robot then tried (fewer BARN
worlds reached on the Jackal's disc: docs/planners.md, "Measured choices
of the code")."""
ESCAPE_COST = 50.0
LOOKAHEAD = 1.0
"""The sub-goal (carrot) is the farthest point of the path within this
(m) of the robot that it sees in a straight line on the map."""
CARROT_REACH = 1.0
"""A carrot nearer than this (m) that is not the object is pushed out to
this distance along its direction, so that "the carrot's cone is free"
means no echo in it at all (a sonar sees 0.65 m)."""


RESTAMP_STEPS = 10
"""A known cell seen again has its step renewed only once it is this many
steps old: a tick that sees only known cells keeps the map as it is."""
BLOCK = 16
"""The map is kept in square blocks of this many cells a side (0.8 m),
so that a tick reads and replaces only the few blocks round the robot."""
CLEAR_WIDTH = 0.5 * CELL
"""A known echo whose point lies this near (m) a beam's centre line, or
anywhere inside the beam's cone, nearer the sonar than the beam's reading
less a cell, is erased: the sonar reports the nearest echo in its cone,
so nothing is there. This clears the phantoms of the cone (an echo from
the edge of a cone is put on its centre line, and such points closed the
0.8 m gap of BARN world 48 that the reference path takes).

**Choice (the whole cone, not its centre line).** The cone is cast as
rays at its edges and centre (``SonarParams.rays_per_beam``); a BARN
cylinder (0.15 m) inside the cone nearer than 0.57 m is always on one of
them, and the cell less of the reading leaves the rest. With the centre
line alone the phantoms a cone's edge had put in a gap stayed until a
centre line crossed them, within 2.5 cm (docs/planners.md, "The
Jackal's disc, branch `jackal2`", has the numbers)."""


def echo_spread(reading: float, sonar) -> float:
    """How far (m) from its centre-line point an echo read at
    ``reading`` (m from the sonar) may have been: the chord from the
    centre of the cone's arc at that range to its edge,
    2 · reading · sin(beam_width / 4) (the sonar reports the nearest echo
    anywhere in its cone, cast to its edges; 0.17 m at d_e = 0.65 m with
    30° cones, 0 for a one-ray sonar)."""
    return 2.0 * reading * math.sin(cone_half_angle(sonar) / 2.0)


def cone_half_angle(sonar) -> float:
    """Half the width (rad) of the cone a sonar's reading covers: 0 for
    a sonar cast as one ray (``rays_per_beam`` 1 or ``beam_width_deg``
    0, as :mod:`~drake_adaptive.systems.sonar` casts it)."""
    if sonar.rays_per_beam <= 1:
        return 0.0
    return math.radians(sonar.beam_width_deg) / 2.0


class EchoMap:
    """The cells (i, j) = floor((u, v) / CELL) that hold an echo not since
    erased by a beam (``CLEAR_WIDTH``), each with the step it was last seen
    at, its echo point and spread.

    Immutable: :meth:`with_echoes` returns ``self`` when nothing changed
    (the common tick: no copy) and a new map otherwise, which shares every
    block it did not change."""

    __slots__ = ("blocks", "_arrays", "_array", "_points", "_near")

    def __init__(self, blocks=None):
        self.blocks = dict(blocks or {})
        """(bi, bj) -> {cell: (step last seen, u, v, e)} of the cells in
        that block (never changed once stored): (u, v) the echo point
        itself (where in its cell the echo was put), e how far from it
        the echo may have been (:func:`echo_spread`)."""
        self._arrays = {}
        self._array = None
        self._points = None
        self._near = None

    @classmethod
    def of_cells(cls, cells):
        """The map of the cells ``cells``, each echo at its centre and
        exactly there (for tests and figures)."""
        return cls.of_points([((c[0] + 0.5) * CELL, (c[1] + 0.5) * CELL)
                              for c in cells])

    @classmethod
    def of_points(cls, points, spreads=None):
        """The map of the echo points ``points`` (world (u, v)), each
        known to ``spreads`` (m; default 0: exactly there). For tests."""
        spreads = [0.0] * len(points) if spreads is None else spreads
        blocks = {}
        for (x, y), e in zip(points, spreads):
            cell = (math.floor(x / CELL), math.floor(y / CELL))
            blocks.setdefault(_block(cell), {})[cell] = (
                0, float(x), float(y), float(e))
        return cls(blocks)

    def __deepcopy__(self, memo):
        return self

    def __copy__(self):
        return self

    def __len__(self):
        return sum(map(len, self.blocks.values()))

    def __contains__(self, cell):
        return cell in self.blocks.get(_block(cell), ())

    def _block_array(self, b):
        """(cells (n, 2) int64, points (n, 2) float, spreads (n,)) of
        block ``b``."""
        a = self._arrays.get(b)
        if a is None:
            block = self.blocks[b]
            keys = sorted(block)
            n = len(keys)
            # From flat iterables: np.fromiter is some twice as fast as
            # np.array on a list of tuples (the same values; the step,
            # an int, is exact as a float).
            values = np.fromiter(
                itertools.chain.from_iterable([block[c] for c in keys]),
                float, 4 * n).reshape(n, 4)
            a = (np.fromiter(itertools.chain.from_iterable(keys), np.int64,
                             2 * n).reshape(n, 2),
                 values[:, 1:3].copy(), values[:, 3].copy())
            self._arrays[b] = a
        return a

    def _near_blocks(self, key):
        """(key, the blocks of the box ``key`` = (bi0, bi1, bj0, bj1)
        looked up, those block dicts (None where no block), the keys of
        the blocks there are, their echo points concatenated (None when
        none), and their cells concatenated in the same order) for this
        map.

        Kept from tick to tick (a new map takes its parent's): the robot
        stays in the same box of blocks for many ticks and most of them
        change none of its blocks, so the points are concatenated again
        only when a block of the box is another object (a block is never
        changed once stored, so the same object is the same cells; the
        objects are compared by identity, not by content, and the kept
        tuple holds them alive)."""
        near = self._near
        if near is not None and near[0] == key:
            cands = near[1]
        else:
            near = None
            cands = tuple((bi, bj)
                          for bi in range(key[0], key[1] + 1)
                          for bj in range(key[2], key[3] + 1))
        found = tuple(map(self.blocks.get, cands))
        if near is not None and all(
                a is b for a, b in zip(near[2], found)):
            return near
        blocks = [b for b, v in zip(cands, found) if v is not None]
        arrays = [self._block_array(b) for b in blocks]
        where = (np.concatenate([a[1] for a in arrays]) if arrays else None)
        cells = (np.concatenate([a[0] for a in arrays]) if arrays else None)
        self._near = near = (key, cands, found, blocks, where, cells)
        return near

    def with_echoes(self, pose, ranges, sonar, step=0, *, near=0.0):
        """The map after one reading at step ``step``: the echo point of
        every beam below d_e added (or, when known, its step renewed once
        ``RESTAMP_STEPS`` old), the cells its centre line crossed erased
        (``CLEAR_WIDTH``). Returns (map, the cells that were added).
        ``near`` (m): the reach of a later :meth:`points_near` at this
        pose, so that both look up one box of blocks (a wider box than
        the beams reach erases the same cells)."""
        body, body_array, max_range, mount, half, spread = _ring(sonar)
        if len(ranges) != len(body):
            raise ValueError(f"with_echoes: {len(ranges)} ranges for a "
                             f"ring of {len(body)} sonars")
        key = _box_key(pose, box_reach(sonar, near))
        u, v, theta = float(pose[0]), float(pose[1]), float(pose[2])
        changed = {}
        near = self._near_blocks(key)
        blocks = near[3]
        if blocks:
            erase = _crossed(near[4], u, v, theta, body_array,
                             np.asarray(ranges, dtype=float), mount,
                             CLEAR_WIDTH, half)
            if len(erase):
                # An erased cell lies in its own block (cell // BLOCK, as
                # every block is keyed): that block is copied less its
                # erased cells, instead of every block round the robot
                # tested and filtered cell by cell.
                for c in set(map(tuple, near[5][erase]
                                 .tolist())):
                    b = (c[0] // BLOCK, c[1] // BLOCK)
                    kept = changed.get(b)
                    if kept is None:
                        kept = changed[b] = dict(self.blocks[b])
                    del kept[c]
        added = []
        for angle, r in zip(body, ranges):
            if r < max_range:
                # The echo point and spread as echo_points and echo_spread
                # give them, in Python floats (the same operations in the
                # same order, so the same values): NumPy costs more than
                # the arithmetic on two or three beams.
                r = float(r)
                a = theta + angle
                d = mount + r
                x = u + d * math.cos(a)
                y = v + d * math.sin(a)
                cell = (math.floor(x / CELL), math.floor(y / CELL))
                b = (cell[0] // BLOCK, cell[1] // BLOCK)
                known = changed.get(b)
                if known is None:
                    known = self.blocks.get(b, {})
                seen = known.get(cell)
                e = 2.0 * r * spread
                # Renewed once RESTAMP_STEPS old, and at once when seen
                # from nearer (half a cell less spread): the point and
                # spread kept are those of the nearest look.
                if seen is None or seen[0] < step - RESTAMP_STEPS or (
                        e < seen[3] - 0.5 * CELL):
                    if b not in changed:
                        changed[b] = dict(known)
                    if seen is not None and seen[3] < e:
                        changed[b][cell] = (step,) + tuple(seen[1:])
                    else:
                        changed[b][cell] = (step, x, y, e)
                    if seen is None:
                        added.append(cell)
        if not changed:
            return self, ()
        return self._with_blocks(changed), tuple(added)

    def forgetting(self, before):
        """The map without the cells last seen before step ``before``."""
        changed = {b: {c: t for c, t in v.items() if t[0] >= before}
                   for b, v in self.blocks.items()
                   if min(t[0] for t in v.values()) < before}
        return self._with_blocks(changed) if changed else self

    def _with_blocks(self, changed):
        blocks = dict(self.blocks)
        arrays = dict(self._arrays)
        for b, v in changed.items():
            arrays.pop(b, None)
            if v:
                blocks[b] = v
            else:
                blocks.pop(b, None)
        # Built without __init__, which would copy the blocks again.
        new = EchoMap.__new__(EchoMap)
        new.blocks = blocks
        new._arrays = arrays
        new._array = None
        new._points = None
        new._near = self._near
        return new

    def array(self) -> np.ndarray:
        """(n, 2) int64 of the cells (built once per map)."""
        if self._array is None:
            parts = [self._block_array(b)[0] for b in sorted(self.blocks)]
            self._array = (np.concatenate(parts) if parts
                           else np.zeros((0, 2), np.int64))
        return self._array

    def spreads(self) -> np.ndarray:
        """(n,) float: how far (m) each cell's echo may lie from its
        point (:func:`echo_spread`), in the order of :meth:`array`."""
        parts = [self._block_array(b)[2] for b in sorted(self.blocks)]
        return np.concatenate(parts) if parts else np.zeros(0)

    def points_near(self, pose, reach: float) -> np.ndarray:
        """(n, 2) float: the echo points of the blocks of the box round
        ``pose`` that holds every point within ``reach`` (m) of it, and
        others beside them (a superset, in no set order). Kept from tick
        to tick with the box :meth:`with_echoes` looked up (its ``near``),
        where :meth:`points` concatenates the whole map again whenever it
        changed."""
        where = self._near_blocks(_box_key(pose, reach))[4]
        return np.zeros((0, 2)) if where is None else where

    def points(self) -> np.ndarray:
        """(n, 2) float: the echo point of each cell, in the order of
        :meth:`array` (built once per map)."""
        if self._points is None:
            parts = [self._block_array(b)[1] for b in sorted(self.blocks)]
            self._points = (np.concatenate(parts) if parts
                            else np.zeros((0, 2)))
        return self._points


def _block(cell):
    return (cell[0] // BLOCK, cell[1] // BLOCK)


def box_reach(sonar, reach: float = 0.0) -> float:
    """The reach (m) of the box of blocks :meth:`EchoMap.with_echoes`
    looks up round the robot: as far as its beams reach (the mount, d_e
    and a cell), or ``reach`` where that is farther."""
    return max(sonar.mount_radius + sonar.max_range + CELL, reach)


def _box_key(pose, reach: float) -> tuple:
    """(bi0, bi1, bj0, bj1): the box of blocks that holds every point
    within ``reach`` (m) of ``pose``."""
    side = BLOCK * CELL
    return (math.floor((pose[0] - reach) / side),
            math.floor((pose[0] + reach) / side),
            math.floor((pose[1] - reach) / side),
            math.floor((pose[1] + reach) / side))


_RINGS = {}


def _ring(sonar):
    """(body-frame beam angles as floats and as an array, d_e, the mount
    radius, the cone's half-angle, sin(half-angle / 2)) of the ring
    ``sonar``: what :meth:`EchoMap.with_echoes` reads of it, worked out
    once per ring (keyed by the values: a ``SonarParams`` can be
    changed)."""
    key = (angles_key(sonar), sonar.mount_radius, sonar.max_range,
           sonar.rays_per_beam, sonar.beam_width_deg)
    ring = _RINGS.get(key)
    if ring is None:
        if len(_RINGS) >= 64:
            _RINGS.clear()
        half = cone_half_angle(sonar)
        ring = _RINGS[key] = (
            body_beam_angle_list(sonar), body_beam_angles(sonar),
            sonar.max_range, sonar.mount_radius, half,
            math.sin(half / 2.0))
    return ring


@_compiled
def _crossed(points, u, v, theta, body, ranges, mount_radius, width, half):
    """The indices of the echo points that lie nearer a beam's sonar than
    its reading less a cell, within ``width`` of its centre line or inside
    its cone of half-angle ``half`` (rad), for a robot at (u, v) heading
    ``theta`` with its beams at ``body`` (rad, body frame) and its sonars
    ``mount_radius`` out on them (as ``mount_points`` and
    ``world_beam_angles`` place them: the same operations).

    Either way the point lies ahead of the sonar and at most
    W = max(width, (longest reading) · tan(half)) from the beam's line,
    which runs through P: a point at d from P then lies within asin(W/d)
    of the beam's direction seen from P, and only those beams are tested
    (``_room.beams_near``: a dense ring tested every beam)."""
    m = body.shape[0]
    mx, my = np.empty(m), np.empty(m)
    dir_x, dir_y = np.empty(m), np.empty(m)
    longest = 0.0
    for k in range(m):
        a = theta + body[k]
        dir_x[k] = math.cos(a)
        dir_y[k] = math.sin(a)
        mx[k] = u + mount_radius * dir_x[k]
        my[k] = v + mount_radius * dir_y[k]
        longest = max(longest, ranges[k])
    lateral = max(width, longest * math.tan(half)) * (1.0 + 1e-9)
    sorted_angles, order = beams_by_angle(body)
    near = np.empty(3 * m, np.int64)
    out = np.empty(points.shape[0], np.int64)
    found = 0
    for n in range(points.shape[0]):
        x = points[n, 0]
        y = points[n, 1]
        d = math.hypot(x - u, y - v)
        window = (math.asin(lateral / d) + WINDOW_SLACK
                  if d > lateral else math.pi)
        count = beams_near(sorted_angles, order,
                           math.atan2(y - v, x - u) - theta, window, near)
        for j in range(count):
            k = near[j]
            fx, fy = x - mx[k], y - my[k]
            along = fx * dir_x[k] + fy * dir_y[k]
            if along <= 0.0 or along >= ranges[k] - CELL:
                continue
            across = abs(fx * dir_y[k] - fy * dir_x[k])
            if across < width or (math.hypot(fx, fy) < ranges[k] - CELL
                                  and across < along * math.tan(half)):
                out[found] = n
                found += 1
                break
    return out[:found]


class Plan:
    """A path found on one map: ``path`` (m, 2) world points from the
    robot's cell to the object, and the grid it was searched on (for the
    line-of-sight test of the carrot). Immutable, copies as itself."""

    __slots__ = ("path", "clearance", "origin", "blocked_radius", "goal")

    def __init__(self, path, clearance, origin, blocked_radius, goal):
        self.path = path
        self.clearance = clearance
        self.origin = origin
        self.blocked_radius = blocked_radius
        self.goal = goal
        path.setflags(write=False)
        clearance.setflags(write=False)

    def __deepcopy__(self, memo):
        return self

    def __copy__(self):
        return self

    def blocked_by(self, cells) -> bool:
        """Whether one of the map cells ``cells`` lies within the blocked
        radius of the path: the plan goes through a newly seen obstacle."""
        if not cells:
            return False
        centres = (np.asarray(cells, dtype=float) + 0.5) * CELL
        d = np.hypot(self.path[None, :, 0] - centres[:, None, 0],
                     self.path[None, :, 1] - centres[:, None, 1])
        return bool(d.min() < self.blocked_radius)


@_compiled
def _cell_costs(clearance, nominal, blocked, soft, si, sj, gi, gj,
                escape_cells, soft_weight, escape_cost, keep_right):
    """Cost of entering each cell: ``escape_cost`` in a blocked cell
    (``clearance``, to where the echoes may be, below ``blocked``) near
    the start or the object, inf elsewhere blocked; else 1 when free, up
    to ``soft_weight`` in the soft band and more within ``blocked`` of an
    echo point (``nominal``: the band's line carried on, e.g. 3.4 at R
    - 5 cm for R = 0.335 m); a free or soft cell left of the line from the
    start to the object costs ``1 + keep_right`` times more."""
    nx, ny = clearance.shape
    cost = np.ones((nx, ny))
    e2 = escape_cells * escape_cells
    for i in range(nx):
        for j in range(ny):
            c = clearance[i, j]
            if c < blocked:
                near = ((i - si) ** 2 + (j - sj) ** 2 <= e2 or
                        (i - gi) ** 2 + (j - gj) ** 2 <= e2)
                cost[i, j] = escape_cost if near else np.inf
                continue
            c = nominal[i, j]
            if c < soft:
                cost[i, j] = 1.0 + (soft_weight - 1.0) * (soft - c) / (
                    soft - blocked)
            if (gi - si) * (j - sj) - (gj - sj) * (i - si) > 0:
                cost[i, j] *= 1.0 + keep_right
    return cost


@_compiled
def _carrot_index(path, clearance, ox, oy, u, v, lookahead, blocked):
    """The index of the farthest path point within ``lookahead`` of (u, v)
    past the point nearest the robot, seen from (u, v) along a segment of
    cells whose clearance is at least ``blocked`` (the first 2 cells of
    the segment, under the robot, are not tested)."""
    nx, ny = clearance.shape
    m = path.shape[0]
    nearest, best_d = 0, np.inf
    for k in range(m):
        d = math.hypot(path[k, 0] - u, path[k, 1] - v)
        if d < best_d:
            nearest, best_d = k, d
    best = min(nearest + 1, m - 1)
    for k in range(nearest, m):
        dx, dy = path[k, 0] - u, path[k, 1] - v
        length = math.hypot(dx, dy)
        if length > lookahead:
            break
        steps = int(length / (0.5 * CELL))
        seen = True
        for s in range(4, steps + 1):
            t = s / max(steps, 1)
            i = int(math.floor((u + t * dx - ox) / CELL))
            j = int(math.floor((v + t * dy - oy) / CELL))
            if 0 <= i < nx and 0 <= j < ny and clearance[i, j] < blocked:
                seen = False
                break
        if seen:
            best = k
    return best


def plan_path(echo_map: EchoMap, start, goal, *, body_radius: float,
              margin: float, keep_right: float = 0.0):
    """A grid path from ``start`` to ``goal`` (world points) on the map,
    with every cell whose centre surely lies within ``body_radius +
    margin`` of an echo (nearer than that to its point less its spread)
    blocked and the cells that may (nearer the point only) costly, or None
    when there is none. Unknown cells are free.
    With ``keep_right`` > 0 a cell left of the line from ``start`` to
    ``goal`` costs that fraction more: of two ways round an obstacle on the
    line that are nearly as long, the path takes the one that keeps it on
    the robot's left.
    """
    blocked = body_radius + margin
    # The soft band is a length of the body (any body); the escape zone is
    # not (``ESCAPE``).
    soft = blocked + SOFT_ZONE * body_radius
    cells = echo_map.array()
    si, sj = math.floor(start[0] / CELL), math.floor(start[1] / CELL)
    gi, gj = math.floor(goal[0] / CELL), math.floor(goal[1] / CELL)
    pad = int(math.ceil((PAD + soft) / CELL))
    lo_i, hi_i = min(si, gi), max(si, gi)
    lo_j, hi_j = min(sj, gj), max(sj, gj)
    if len(cells):
        lo_i, hi_i = min(lo_i, cells[:, 0].min()), max(hi_i, cells[:, 0].max())
        lo_j, hi_j = min(lo_j, cells[:, 1].min()), max(hi_j, cells[:, 1].max())
    i0, j0 = int(lo_i) - pad, int(lo_j) - pad
    nx, ny = int(hi_i) + pad + 1 - i0, int(hi_j) + pad + 1 - j0
    # The blocked test reads the distance to where the echo may be (the
    # point's distance plus its spread: surely touching); the soft band's
    # cost reads the distance to the point itself, so that a cell that
    # may touch (within R of the point, not surely) costs more than the
    # band (see the module's docstring).
    clearance, nominal = distance_to_points(
        echo_map.points(), echo_map.spreads(), i0, j0, nx, ny, soft, CELL)
    cost = _cell_costs(clearance, nominal, blocked, soft, si - i0, sj - j0,
                       gi - i0, gj - j0,
                       int(math.ceil(ESCAPE / CELL - 1e-9)), SOFT_WEIGHT,
                       ESCAPE_COST, float(keep_right))
    # A* (octile heuristic, no corner cutting): a diagonal step needs both
    # cells beside it passable, so the body never squeezes between two.
    found = shortest_path(cost, (si - i0, sj - j0), (gi - i0, gj - j0))
    if len(found) == 0:
        return None
    path = (found + np.array([i0, j0]) + 0.5) * CELL
    path[-1] = goal
    return Plan(path, clearance, (i0 * CELL, j0 * CELL), blocked,
                (float(goal[0]), float(goal[1])))


def carrot(plan: Plan, pose):
    """The sub-goal on ``plan`` for a robot at ``pose``: the farthest path
    point within ``LOOKAHEAD`` in line of sight on the map; the object
    itself when that is it, else pushed out to ``CARROT_REACH``."""
    u, v = float(pose[0]), float(pose[1])
    k = _carrot_index(plan.path, plan.clearance, plan.origin[0],
                      plan.origin[1], u, v, LOOKAHEAD, plan.blocked_radius)
    if k == len(plan.path) - 1:
        return plan.goal
    x, y = float(plan.path[k, 0]), float(plan.path[k, 1])
    d = math.hypot(x - u, y - v)
    if d < 1e-9:
        return (x, y)
    scale = max(1.0, CARROT_REACH / d)
    return (u + (x - u) * scale, v + (y - v) * scale)
