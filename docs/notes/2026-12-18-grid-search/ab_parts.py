import importlib.util, math, pickle, statistics, sys, time
import numpy as np
from drake_adaptive.geometry import grid
from drake_adaptive.planners import _echo_map as em
spec = importlib.util.spec_from_file_location("old_em", "/tmp/grid_old/drake_adaptive/planners/_echo_map.py")
old = importlib.util.module_from_spec(spec); spec.loader.exec_module(old)
calls = pickle.load(open(sys.argv[1], "rb"))
T = {k: [] for k in ("old dt", "new dt", "old astar", "new path", "old costs", "new costs", "old plan", "new plan")}
maps = {}
for cells, start, goal, kw in calls:
    body, margin, kr = kw["body_radius"], kw["margin"], kw.get("keep_right", 0.0)
    blocked = body + margin; soft = blocked + em.SOFT_ZONE * body
    si, sj = math.floor(start[0] / em.CELL), math.floor(start[1] / em.CELL)
    gi, gj = math.floor(goal[0] / em.CELL), math.floor(goal[1] / em.CELL)
    pad = int(math.ceil((em.PAD + soft) / em.CELL))
    lo_i, hi_i = min(si, gi), max(si, gi); lo_j, hi_j = min(sj, gj), max(sj, gj)
    if len(cells):
        lo_i, hi_i = min(lo_i, cells[:, 0].min()), max(hi_i, cells[:, 0].max())
        lo_j, hi_j = min(lo_j, cells[:, 1].min()), max(hi_j, cells[:, 1].max())
    i0, j0 = int(lo_i) - pad, int(lo_j) - pad
    nx, ny = int(hi_i) + pad + 1 - i0, int(hi_j) + pad + 1 - j0
    c = grid.distance_to_cells(cells, i0, j0, nx, ny, soft, em.CELL)
    cost = em._cell_costs(c, blocked, soft, si - i0, sj - j0, gi - i0, gj - j0,
                          int(math.ceil(em.ESCAPE * body / em.CELL - 1e-9)), em.SOFT_WEIGHT, em.ESCAPE_COST, float(kr))
    s, g = (si - i0, sj - j0), (gi - i0, gj - j0)
    r = {k: [] for k in T}
    for _ in range(5):
        t0 = time.perf_counter(); old._clearance_grid(cells, i0, j0, nx, ny, soft)
        t1 = time.perf_counter(); grid.distance_to_cells(cells, i0, j0, nx, ny, soft, em.CELL)
        t2 = time.perf_counter(); old._astar(cost, *s, *g)
        t3 = time.perf_counter(); grid.shortest_path(cost, s, g)
        t4 = time.perf_counter()
        args = (c, blocked, soft, si - i0, sj - j0, gi - i0, gj - j0, int(math.ceil(em.ESCAPE * body / em.CELL - 1e-9)), em.SOFT_WEIGHT, em.ESCAPE_COST, float(kr))
        m = maps.get(id(cells))
        if m is None:
            m = maps[id(cells)] = em.EchoMap.of_cells(map(tuple, cells.tolist())); m.array()
        t5 = time.perf_counter(); old._cell_costs(*args)
        t6 = time.perf_counter(); em._cell_costs(*args)
        t7 = time.perf_counter(); old.plan_path(m, start, goal, **kw)
        t8 = time.perf_counter(); em.plan_path(m, start, goal, **kw)
        t9 = time.perf_counter()
        for k, dt in zip(T, (t1 - t0, t2 - t1, t3 - t2, t4 - t3, t6 - t5, t7 - t6, t8 - t7, t9 - t8)): r[k].append(dt)
    for k in T: T[k].append(statistics.median(r[k]))
for k, v in T.items():
    print(f"{k}: median {1e3*statistics.median(v):.4f} ms, p90 {1e3*sorted(v)[int(.9*len(v))]:.4f} ms")
