"""Compiled inner loops (numba) for the per-tick geometry.

The sonar ring casts 24 rays every control tick. In NumPy that is some forty
array operations on arrays of a few dozen elements, and NumPy's cost there
is per operation, not per element, so the ray cast alone was a large part
of a tick; compiled by numba the same loops cost a small fraction of it
(``drake-adaptive bench``). The tests check them against a brute-force
march along each ray (``tests/test_properties.py``) and against hand-worked
ranges (``tests/test_sonar.py``).
"""

from drake_adaptive.geometry._compiled import compiled as _compiled


@_compiled
def cast_body_rays(u, v, c, s, origin_x, origin_y, dir_x, dir_y,
                   start_x, start_y, span_x, span_y,
                   center_x, center_y, radius_sq, max_range, out):
    """Ranges of rays given in the body frame of a body at (u, v) whose
    heading has cosine ``c`` and sine ``s``, against segments (start, span)
    and disks (center, radius²), capped at ``max_range``; written to
    ``out``. A ray starting inside a disk reads 0."""
    for k in range(origin_x.shape[0]):
        x0 = u + c * origin_x[k] - s * origin_y[k]
        y0 = v + s * origin_x[k] + c * origin_y[k]
        ux = c * dir_x[k] - s * dir_y[k]
        uy = s * dir_x[k] + c * dir_y[k]
        best = max_range
        for e in range(start_x.shape[0]):
            denom = ux * span_y[e] - uy * span_x[e]
            if denom == 0.0:
                continue
            wx = start_x[e] - x0
            wy = start_y[e] - y0
            t = (wx * span_y[e] - wy * span_x[e]) / denom
            if t < 0.0 or t >= best:
                continue
            along = (wx * uy - wy * ux) / denom
            if 0.0 <= along <= 1.0:
                best = t
        for d in range(center_x.shape[0]):
            fx = center_x[d] - x0
            fy = center_y[d] - y0
            q = fx * fx + fy * fy - radius_sq[d]
            if q <= 0.0:
                best = 0.0
                break
            b = fx * ux + fy * uy
            disc = b * b - q
            if disc < 0.0:
                continue
            near = b - disc ** 0.5
            if 0.0 <= near < best:
                best = near
        out[k] = best
    return out


@_compiled
def beam_minimum(ray_ranges, rays_per_beam, out):
    """The nearest echo of each beam from its consecutive rays."""
    for i in range(out.shape[0]):
        best = ray_ranges[i * rays_per_beam]
        for j in range(1, rays_per_beam):
            r = ray_ranges[i * rays_per_beam + j]
            if r < best:
                best = r
        out[i] = best
    return out


def warm_up() -> None:
    """Compiles (or loads from the cache) both kernels now, so that the
    first control tick does not pay for it. Idempotent and cheap after the
    first call."""
    import numpy as np
    empty, one = np.zeros(0), np.zeros(1)
    cast_body_rays(0.0, 0.0, 1.0, 0.0, one, one, one, one, empty, empty,
                   empty, empty, empty, empty, empty, 1.0, one)
    beam_minimum(one, 1, one)
