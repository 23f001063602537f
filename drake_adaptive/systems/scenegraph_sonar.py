"""A ring of range sensors (by default the paper's eight sonars), sensing
the proximity geometry of a SceneGraph."""

import math
import typing

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import QueryObject

from drake_adaptive.params import (
    POSITIVE, Range, SonarParams, argument_error, number_problem,
    raise_problems)
from drake_adaptive.systems.sonar import SampledRing
from drake_adaptive.systems._ports import port_accessor

SONAR_HEIGHT = 0.15
"""Height (m) above the floor z = 0 of the plane the beams sweep."""


def check_geometry_ids(owner: str, argument: str, ids) -> frozenset:
    """``ids`` as a frozenset of GeometryIds (``TypeError`` naming the
    argument and the first item that is not one)."""
    from pydrake.geometry import GeometryId
    if isinstance(ids, (str, bytes)) or not hasattr(ids, "__iter__"):
        raise argument_error(owner, argument, "an iterable of GeometryId",
                             ids)
    ids = list(ids)
    for k, item in enumerate(ids):
        if not isinstance(item, GeometryId):
            raise argument_error(owner, f"{argument}[{k}]", "a GeometryId",
                                 item)
    return frozenset(ids)


class SceneGraphSonarRing(SampledRing):
    """A sensor ring sampled periodically against a SceneGraph's geometry.

    .. pydrake_system::

        name: SceneGraphSonarRing
        input_ports:
        - pose
        - query_object
        output_ports:
        - ranges

    - ``pose`` [u, v, θ] (m, m, rad) of the robot's point P, world frame.
    - ``query_object``: SceneGraph's ``query`` output.
    - ``ranges`` [d_s1 .. d_sn] (m), one per sensor of ``sonar``, exactly
      as :class:`SonarRing`'s: the ring's sensor order, the nearest echo
      in each beam's cone measured from the body edge, ``max_range`` (d_e)
      when nothing is within d_e.

    The rays are :class:`SonarGeometry`'s (the same as SonarRing's), laid
    in the horizontal plane z = ``height``. Anything with a proximity role
    echoes — boxes, cylinders, spheres, capsules, ellipsoids, convex meshes,
    half spaces, other robots — except ``excluded_geometries`` (the ring's
    own body, so that rays leaving its edge do not see it).

    Each ray is sphere traced: from its origin it steps by the signed
    distance to the nearest geometry (``ComputeSignedDistanceToPoint``,
    culled to what could still be hit within d_e) until

    - that distance is below ``tolerance``: an echo at the distance
      travelled (a start inside a geometry reads 0);
    - nothing is within the rest of the range, or d_e is reached: no echo;
    - ``max_iterations`` steps were taken: an echo at the distance
      travelled, a lower bound of the true range.

    So a reading is never beyond the true range, and the surface lies
    within ``tolerance`` of the reported point. At normal incidence the
    error is below ``tolerance``; at an incidence β from the surface it is
    below ``tolerance`` / sin β, and a *grazing* ray — one passing within
    ``tolerance`` of a surface without meeting it, or running alongside one
    so that the iteration cap ends it — reads an echo there (a real
    sonar's cone would echo too). The beam is the minimum of its rays.

    **A dense ring.** The query at P gives, for every geometry that can
    echo, a plane it lies behind; a ray that meets none of those planes
    nearer than d_e less ``tolerance`` reads d_e without a trace (the
    trace would find nothing nearer than ``tolerance`` along it), worked
    out for all rays at once. On a laser's 720 rays most of a tick went
    to tracing rays with nothing in front of them.

    The ring samples once per ``sonar.period`` and at initialization, with
    a discrete update (the output is state, so it does not feed through
    from the query object and no algebraic loop forms through SceneGraph).
    """

    get_query_object_input_port = port_accessor("_query_input")

    def __init__(self, *, sonar: SonarParams = None,
                 excluded_geometries: typing.Iterable = (),
                 height: float = SONAR_HEIGHT, tolerance: float = 1e-5,
                 max_iterations: int = 64):
        super().__init__(sonar)
        excluded_geometries = check_geometry_ids(
            "SceneGraphSonarRing", "excluded_geometries", excluded_geometries)
        raise_problems(
            [(name, message) for name, value, allowed in (
                ("height", height, None), ("tolerance", tolerance, POSITIVE),
                ("max_iterations", max_iterations,
                 Range(low=1, closed_low=True)))
             for message in [number_problem(value, allowed)] if message],
            "SceneGraphSonarRing")
        self._excluded = frozenset(excluded_geometries)
        self._height = float(height)
        self._tolerance = float(tolerance)
        self._max_iterations = int(max_iterations)
        g = self._geometry
        self._rays = list(zip(g.origin_x.tolist(), g.origin_y.tolist(),
                              g.dir_x.tolist(), g.dir_y.tolist()))
        self._body_rays = (g.origin_x, g.origin_y, g.dir_x, g.dir_y)
        self._query_input = self.DeclareAbstractInputPort(
            "query_object", AbstractValue.Make(QueryObject()))

    @property
    def tolerance(self) -> float:
        return self._tolerance

    @property
    def max_iterations(self) -> int:
        return self._max_iterations

    def measure(self, query_object: QueryObject, pose) -> np.ndarray:
        """The ranges the ring reads at ``pose`` in the scene of
        ``query_object``."""
        u, v, theta = float(pose[0]), float(pose[1]), float(pose[2])
        z = self._height
        # One culled query at P: in open space every beam is d_e at once.
        around = self._near(query_object, np.array([u, v, z]), self._reach)
        if not around:
            return self._no_echo.copy()
        c, s = math.cos(theta), math.sin(theta)
        max_range = self._max_range
        ray_ranges = np.full(len(self._rays), max_range)
        first = {}
        for k in np.flatnonzero(self._may_echo(around, u, v, c, s)).tolist():
            ox, oy, dx, dy = self._rays[k]
            x0, y0 = u + c * ox - s * oy, v + s * ox + c * oy
            ux, uy = c * dx - s * dy, s * dx + c * dy
            # The rays of one beam share their origin, hence the first query.
            key = (ox, oy)
            if key not in first:
                first[key] = (self._near(query_object, np.array([x0, y0, z]),
                                         max_range)
                              if self._may_be_near(around, x0 - u, y0 - v)
                              else [])
            ray_ranges[k] = self._trace(query_object, x0, y0, ux, uy,
                                        first[key])
        return self._geometry.beam_ranges(ray_ranges)

    def _may_echo(self, around, u, v, c, s) -> np.ndarray:
        """Per ray: whether some geometry's plane (from the query at P,
        ``around``) lets the ray come within ``tolerance`` of it before
        d_e (see the class). A convex geometry at distance d from P with
        unit gradient n there lies where n·(x - P) <= -d; along the ray
        o + t·w, n·(x - P) = n·(o - P) + t n·w, so the ray is farther than
        ``tolerance`` from that side for every t in [0, d_e] when both
        ends are (it is linear in t)."""
        ox, oy, dx, dy = self._body_rays
        # World offsets of the origins from P and the world directions.
        wx, wy = c * ox - s * oy, s * ox + c * oy
        ux, uy = c * dx - s * dy, s * dx + c * dy
        limit = self._tolerance * (1.0 + 1e-9) + 1e-9
        may = np.zeros(len(ox), dtype=bool)
        for d, gx, gy in around:
            start = d + gx * wx + gy * wy
            end = start + self._max_range * (gx * ux + gy * uy)
            may |= (start <= limit) | (end <= limit)
        return may

    def _may_be_near(self, around, du, dv) -> bool:
        """Whether anything may lie within d_e of P + (du, dv), from what is
        near P: each convex geometry lies behind the plane through its point
        nearest P, normal to the gradient there, so it is at least that
        plane's distance from the offset point. When every geometry is
        farther than d_e so, the query there would find nothing and the
        trace would read d_e: skipping it changes no reading."""
        limit = self._max_range * (1.0 + 1e-9) + 1e-9
        return any(d + gx * du + gy * dv <= limit for d, gx, gy in around)

    def _near(self, query_object, point, threshold) -> list:
        """(signed distance, the unit gradient's x and y) of each sensed
        geometry within ``threshold`` of ``point``, as Python floats (the
        same values: the trace's arithmetic on NumPy scalars, and the
        geometry id looked up with nothing excluded, were most of a
        dense ring's tick)."""
        results = query_object.ComputeSignedDistanceToPoint(point, threshold)
        if self._excluded:
            results = [result for result in results
                       if result.id_G not in self._excluded]
        return [(result.distance, *result.grad_W[:2].tolist())
                for result in results]

    def _trace(self, query_object, x0, y0, ux, uy, near) -> float:
        max_range, tol = self._max_range, self._tolerance
        t = 0.0
        point = np.array([x0, y0, self._height])
        for _ in range(self._max_iterations):
            if not near:
                return max_range  # nothing within the rest of the range
            step = math.inf
            for d, gx, gy in near:
                if d < tol:
                    return t
                # Every shape SceneGraph measures points against is convex,
                # so it lies behind the plane through its nearest point
                # normal to the gradient: the ray cannot meet it before
                # that plane (never, when running parallel or away).
                closing = -(gx * ux + gy * uy)
                if closing * max_range > d:
                    step = min(step, d / closing)
            t += step
            if t >= max_range:
                return max_range
            point[0], point[1] = x0 + t * ux, y0 + t * uy
            near = self._near(query_object, point, max_range - t + tol)
        return t

    def _rebuilt(self, sonar: SonarParams):
        return SceneGraphSonarRing(
            sonar=sonar, excluded_geometries=self._excluded,
            height=self._height, tolerance=self._tolerance,
            max_iterations=self._max_iterations)

    def _read(self, context, ring) -> np.ndarray:
        return ring.measure(self._query_input.Eval(context),
                            self._pose_input.Eval(context))
