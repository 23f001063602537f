"""scipy.ndimage's distance transform on the recorded echo-map grids vs the
numba stamp of the old tree; and scipy.ndimage.label vs the numba flood on a
BARN reachability grid. Medians."""
import os
import math, pickle, statistics, sys, time
sys.path.append("/tmp/grid_work/scipy_probe")
import numpy as np, scipy, scipy.ndimage as ndi
from drake_adaptive.planners import _echo_map as em
calls = pickle.load(open("/tmp/grid_work/calls.pkl", "rb"))
ts, tn, same = [], [], 0
for cells, start, goal, kw in calls:
    body, margin = kw["body_radius"], kw["margin"]
    soft = body + margin + em.SOFT_ZONE * body
    si, sj = math.floor(start[0] / em.CELL), math.floor(start[1] / em.CELL)
    gi, gj = math.floor(goal[0] / em.CELL), math.floor(goal[1] / em.CELL)
    pad = int(math.ceil((em.PAD + soft) / em.CELL))
    lo_i, hi_i = min(si, gi), max(si, gi); lo_j, hi_j = min(sj, gj), max(sj, gj)
    if len(cells):
        lo_i, hi_i = min(lo_i, cells[:, 0].min()), max(hi_i, cells[:, 0].max())
        lo_j, hi_j = min(lo_j, cells[:, 1].min()), max(hi_j, cells[:, 1].max())
    i0, j0 = int(lo_i) - pad, int(lo_j) - pad
    nx, ny = int(hi_i) + pad + 1 - i0, int(hi_j) + pad + 1 - j0
    for rep in range(3):
        t = time.perf_counter()
        a = em._clearance_grid(cells, i0, j0, nx, ny, soft)
        t1 = time.perf_counter()
        m = np.ones((nx, ny), bool)
        m[cells[:, 0] - i0, cells[:, 1] - j0] = False
        b = np.minimum(ndi.distance_transform_edt(m) * em.CELL, soft) if len(cells) else np.full((nx, ny), soft)
        t2 = time.perf_counter()
    tn.append(t1 - t); ts.append(t2 - t1); same += np.array_equal(a, b)
print(f"scipy {scipy.__version__}: echo clearance numba stamp median {1e3*statistics.median(tn):.3f} ms, "
      f"scipy edt median {1e3*statistics.median(ts):.3f} ms; bit-identical {same}/{len(calls)}")
from drake_adaptive.worlds import reachability as R
from drake_adaptive.worlds.barn import load_barn_scenario
s = load_barn_scenario(os.environ["BARN_DIR"], 0, body_radius=0.2)
res = R.RESOLUTION
c, u0, v0 = R.clearance_grid(s.obstacles, (-3.0, -1.0, 2.34, 12.84), res, 0.21)
free = c >= 0.2 - res / math.sqrt(2)
si, sj = R._cells_near(s.starts[0], 0.0, u0, v0, c.shape, res)
R._flood4(free, si, sj)
a, b = [], []
for rep in range(3):
    t = time.perf_counter(); R._flood4(free, si, sj); t1 = time.perf_counter()
    ndi.label(free); t2 = time.perf_counter()
    a.append(t1 - t); b.append(t2 - t1)
print(f"grid {free.shape}: numba flood4 median {statistics.median(a):.3f} s, ndimage.label median {statistics.median(b):.3f} s")
