"""scipy.sparse.csgraph.dijkstra on BARN world 0's conservative grid (5 mm)
vs the old numba heapq Dijkstra: graph build + search, one run each."""
import os
import math, sys, time
sys.path.append("/tmp/grid_work/scipy_probe")
import numpy as np, scipy.sparse as sp, scipy.sparse.csgraph as csg
from drake_adaptive.worlds import reachability as R
from drake_adaptive.worlds.barn import load_barn_scenario
s = load_barn_scenario(os.environ["BARN_DIR"], 0, body_radius=0.2)
res = R.RESOLUTION
from drake_adaptive.geometry.obstacles import ObstacleField
f = ObstacleField(s.obstacles); ul, vl, uh, vh = f.bounds()
pts = np.asarray([s.starts[0][:2], s.goal, [ul, vl], [uh, vh]], float)
m = 2 * 0.2 + 4 * res
c, u0, v0 = R.clearance_grid(s.obstacles, (*(pts.min(0) - m), *(pts.max(0) + m)), res, 0.21)
free = c >= 0.2 + res / math.sqrt(2)
si, sj = R._cells_near(s.starts[0], 0.0, u0, v0, c.shape, res)
gi, gj = R._cells_near(s.goal, max(s.planner.goal_tolerance, res), u0, v0, c.shape, res)
goal = np.zeros(c.shape, bool); goal[gi, gj] = True
t = time.perf_counter(); d_old = R._dijkstra8(free, si, sj, goal); t_old = time.perf_counter() - t
t = time.perf_counter(); d_old = R._dijkstra8(free, si, sj, goal); t_old = time.perf_counter() - t
t0 = time.perf_counter()
nu, nv = free.shape; idx = np.arange(nu * nv).reshape(nu, nv)
rows, cols, w = [], [], []
for di, dj in ((0, 1), (1, 0), (1, 1), (1, -1)):
    A = np.zeros_like(free); B = np.zeros_like(free)
    ia = idx[max(0,-di):nu-max(0,di), max(0,-dj):nv-max(0,dj)]
    ib = idx[max(0,di):nu-max(0,-di), max(0,dj):nv-max(0,-dj)]
    ok = free.ravel()[ia] & free.ravel()[ib]
    rows.append(ia[ok]); cols.append(ib[ok]); w.append(np.full(ok.sum(), math.sqrt(2.0) if di and dj else 1.0))
r = np.concatenate(rows); cc = np.concatenate(cols); ww = np.concatenate(w)
g = sp.csr_matrix((ww, (r, cc)), shape=(nu * nv, nu * nv))
t1 = time.perf_counter()
d = csg.dijkstra(g, directed=False, indices=idx[si, sj], min_only=True)
t2 = time.perf_counter()
print(f"grid {free.shape}, {len(ww)} edges: csgraph build {t1-t0:.2f} s + dijkstra {t2-t1:.2f} s; "
      f"numba heapq dijkstra {t_old:.2f} s; lengths {d[idx[gi, gj]].min()*res:.6f} vs {d_old*res:.6f}")
