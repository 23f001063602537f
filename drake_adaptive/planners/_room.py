"""Compiled inner loops of ``extended``'s stopping rule: how far the body
can move along a fan of directions (:func:`least_free`, the loop of
:func:`~drake_adaptive.planners.extended.free_distance`) and which
remembered echoes lie in no cone (:func:`blind_points`, the loop of
:func:`~drake_adaptive.planners.extended.unseen_echoes`).

The rules, their choices and their numbers are written beside those two
functions; this module only runs them. Why compiled: a step asks for the
free distance along 2-5 directions, each over eight cones at four points
and over every blind echo, and tests every echo near the body against
every cone; in Python these were a fifth of a BARN run's CPU (profile:
docs/notes/2026-12-23-peer-sensing-and-cost.md). The
arithmetic is the same, operation for operation, in IEEE doubles (numba
contracts no multiply-add without ``fastmath``), and the trigonometry is
the C library's, as Python's ``math`` and, on this project's machines,
NumPy's (200,000 random angles compared; a NumPy built with SVML on an
AVX-512 CPU may differ from it in the last bit, which moves no rule but
can move a row's last digits): the planner's steps are the same bits
(``tests/test_room.py`` keeps the Python rules as the specification and
compares both).
"""

import math

import numpy as np

from drake_adaptive.geometry._compiled import compiled as _compiled


@_compiled
def _wrap(angle):
    # params.wrap_angle: Python's float % (numba keeps its sign rule).
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@_compiled
def free_along(px, py, theta, direction, ranges, body_angles, half,
               cover_half, max_range, mount, body, remembered, spread):
    """The free distance along the world ``direction`` of a disc of
    radius ``body`` at (px, py) heading ``theta``; the arguments as in
    :func:`least_free`."""
    bearing = _wrap(direction - theta)
    covered = False
    for k in range(body_angles.shape[0]):
        if abs(_wrap(bearing - body_angles[k])) <= cover_half + 1e-9:
            covered = True
            break
    if not covered:
        return 0.0
    ux, uy = math.cos(direction), math.sin(direction)
    free = max_range
    reach = body + spread
    for n in range(remembered.shape[0]):
        fx, fy = remembered[n, 0] - px, remembered[n, 1] - py
        along, across = fx * ux + fy * uy, abs(fx * uy - fy * ux)
        if along > 0.0 and across < reach:
            free = min(free, along - math.sqrt(reach * reach
                                               - across * across))
    corners = np.empty(4)
    for k in range(body_angles.shape[0]):
        r = ranges[k]
        if r >= max_range:
            continue
        beam = theta + body_angles[k]
        echo = mount + r
        corners[0] = beam - half
        corners[1] = beam
        corners[2] = beam + half
        corners[3] = beam + max(-half, min(half, _wrap(direction - beam)))
        for c in range(4):
            fx, fy = echo * math.cos(corners[c]), echo * math.sin(corners[c])
            along, across = fx * ux + fy * uy, abs(fx * uy - fy * ux)
            if along > 0.0 and across < body:
                free = min(free, along - math.sqrt(body * body
                                                   - across * across))
    return max(0.0, free)


@_compiled
def least_free(px, py, theta, low, high, count, ranges, body_angles, half,
               cover_half, max_range, mount, body, remembered, spread):
    """The least free distance over the ``count`` + 1 directions
    theta + low + (high - low)·k/count, k = 0 … count (``paced_step``'s
    fan; ``count`` 0 is the one direction theta + low). ``ranges`` (8,)
    the cleaned readings, ``body_angles`` (8,) the beams' body angles,
    ``half`` the cone's half-width, ``cover_half`` that of
    ``beam_covering`` (rad), ``remembered`` (n, 2) world echo points."""
    least = np.inf
    for k in range(count + 1):
        direction = theta + low + (high - low) * k / count if count else (
            theta + low)
        least = min(least, free_along(
            px, py, theta, direction, ranges, body_angles, half, cover_half,
            max_range, mount, body, remembered, spread))
    return least


@_compiled
def beams_by_angle(body_angles):
    """(sorted, order): the beams' body angles wrapped into [-π, π) and
    sorted, and the beam index of each, for :func:`beams_near`."""
    wrapped = np.empty(body_angles.shape[0])
    for k in range(body_angles.shape[0]):
        wrapped[k] = _wrap(body_angles[k])
    order = np.argsort(wrapped, kind="mergesort")
    return wrapped[order], order


@_compiled
def beams_near(sorted_angles, order, bearing, window, out):
    """The beams whose body angle lies within ``window`` (rad) of the
    body-frame ``bearing``, written to ``out``; returns how many.

    Why: on a dense ring (a laser's 720 beams) the tests of a point
    against every beam were most of a tick; a beam can hold a point only
    near the point's bearing from P (each caller bounds how near), so
    only those beams are tested, with the same test. A window of π/2 or
    more is every beam."""
    m = sorted_angles.shape[0]
    if window >= 0.5 * math.pi:
        for k in range(m):
            out[k] = order[k]
        return m
    count = 0
    b = _wrap(bearing)
    # The window may run over ±π: look at it where it is and one turn
    # either side of it.
    for shift in (-2.0 * math.pi, 0.0, 2.0 * math.pi):
        lo, hi = b - window + shift, b + window + shift
        if hi < -math.pi or lo >= math.pi:
            continue
        j = np.searchsorted(sorted_angles, lo)
        while j < m and sorted_angles[j] <= hi:
            out[count] = order[j]
            count += 1
            j += 1
    return count


WINDOW_SLACK = 1e-7
"""Added (rad) to every window :func:`beams_near` is asked for: the
bounds are exact in real numbers, and this keeps a beam whose test the
rounding of the bearing would otherwise skip (the test, not the window,
decides)."""


@_compiled
def blind_points(points, px, py, theta, body_angles, half, mount, max_range,
                 reach, strict):
    """(m, 2): the rows of ``points`` (world echo points) within ``reach``
    of (px, py) (nearer than it when ``strict``) that lie in no cone: none
    whose sonar (at ``mount`` on the rim, direction theta + body angle) is
    within ``max_range`` of it with it at most ``half`` off the centre
    line.

    A point farther than ``mount`` from P that a cone holds lies within
    ``half`` of that beam's direction as seen from P too (the sonar sits
    on the beam's line through P, behind the point: the angle at P is at
    most the angle at the sonar), so only the beams within ``half`` of
    the point's bearing are tested (:func:`beams_near`); a point within
    ``mount`` is tested against every beam."""
    count = body_angles.shape[0]
    mx, my, angle = np.empty(count), np.empty(count), np.empty(count)
    for k in range(count):
        angle[k] = theta + body_angles[k]
        mx[k] = px + mount * math.cos(angle[k])
        my[k] = py + mount * math.sin(angle[k])
    sorted_angles, order = beams_by_angle(body_angles)
    near = np.empty(3 * count, np.int64)
    out = np.empty((points.shape[0], 2))
    m = 0
    for n in range(points.shape[0]):
        x, y = points[n, 0], points[n, 1]
        d = math.hypot(x - px, y - py)
        # Written so that a NaN point is dropped, as NumPy's mask did.
        if not (d < reach if strict else d <= reach):
            continue
        if d > mount * (1.0 + 1e-9) + 1e-9:
            found = beams_near(sorted_angles, order,
                               math.atan2(y - py, x - px) - theta,
                               half + WINDOW_SLACK, near)
        else:
            found = beams_near(sorted_angles, order, 0.0, math.pi, near)
        seen = False
        for j in range(found):
            k = near[j]
            dx, dy = x - mx[k], y - my[k]
            off = abs((math.atan2(dy, dx) - angle[k] + math.pi)
                      % (2.0 * math.pi) - math.pi)
            if math.hypot(dx, dy) <= max_range and off <= half:
                seen = True
                break
        if not seen:
            out[m, 0], out[m, 1] = x, y
            m += 1
    return out[:m]
