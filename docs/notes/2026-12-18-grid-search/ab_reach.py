"""Old reachability kernels (heapq Dijkstra, flood) vs new (geometry/grid) on
the same BARN grids, interleaved in one process; seconds."""
import os
import importlib.util, math, statistics, sys, time
import numpy as np
from drake_adaptive.geometry import grid
from drake_adaptive.geometry.obstacles import ObstacleField
from drake_adaptive.worlds import reachability as R
from drake_adaptive.worlds.barn import load_barn_scenario
spec = importlib.util.spec_from_file_location("old_r", "/tmp/grid_old/drake_adaptive/worlds/reachability.py")
old = importlib.util.module_from_spec(spec); spec.loader.exec_module(old)
T = {"old dijkstra": [], "new dijkstra": [], "old flood": [], "new flood": [], "old clearance": [], "new clearance": []}
for k in map(int, sys.argv[1:]):
    s = load_barn_scenario(os.environ["BARN_DIR"], k, body_radius=0.2)
    res = R.RESOLUTION; radius = 0.2; slack = res / math.sqrt(2.0)
    f = ObstacleField(s.obstacles); ul, vl, uh, vh = f.bounds()
    pts = np.asarray([s.starts[0][:2], s.goal, [ul, vl], [uh, vh]], float)
    m = 2 * radius + 4 * res
    bounds = (*(pts.min(0) - m), *(pts.max(0) + m))
    t = time.perf_counter(); c, u0, v0 = old.clearance_grid(s.obstacles, bounds, res, radius + 2 * res); T["old clearance"].append(time.perf_counter() - t)
    t = time.perf_counter(); c2, _, _ = grid.clearance_to_obstacles(s.obstacles, bounds, res, radius + 2 * res); T["new clearance"].append(time.perf_counter() - t)
    assert np.array_equal(c, c2)
    si, sj = R._cells_near(s.starts[0], 0.0, u0, v0, c.shape, res)
    gi, gj = R._cells_near(s.goal, max(s.planner.goal_tolerance, res), u0, v0, c.shape, res)
    goal = np.zeros(c.shape, bool); goal[gi, gj] = True
    free = c >= radius + slack; ofree = c >= radius - slack
    for rep in range(2):
        t = time.perf_counter(); a = old._dijkstra8(free, si, sj, goal); t1 = time.perf_counter()
        b = grid.shortest_length(free, si, sj, goal); t2 = time.perf_counter()
        old._flood4(ofree, si, sj); t3 = time.perf_counter(); grid.connected4(ofree, si, sj); t4 = time.perf_counter()
        assert a == b, (a, b)
        if rep:
            T["old dijkstra"].append(t1 - t); T["new dijkstra"].append(t2 - t1); T["old flood"].append(t3 - t2); T["new flood"].append(t4 - t3)
for k, v in T.items():
    print(f"{k}: median {statistics.median(v):.3f} s")
