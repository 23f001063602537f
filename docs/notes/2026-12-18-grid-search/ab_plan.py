"""In one process, old plan_path (from /tmp/grid_old) and new plan_path (this
tree) on the same recorded searches, interleaved call by call; medians of
each search's best of 5, then the median over searches."""
import importlib.util, pickle, statistics, sys, time
import numpy as np
from drake_adaptive.planners import _echo_map as new
spec = importlib.util.spec_from_file_location("old_em", "/tmp/grid_old/drake_adaptive/planners/_echo_map.py")
old = importlib.util.module_from_spec(spec); spec.loader.exec_module(old)
calls = pickle.load(open(sys.argv[1], "rb"))
maps = [new.EchoMap.of_cells(map(tuple, c.tolist())) for c, *_ in calls]
T = {"old": [], "new": []}
for k, (c, s, g, kw) in enumerate(calls):
    m = maps[k]; m.array()
    for name, mod in (("old", old), ("new", new)):
        mod.plan_path(m, s, g, **kw)
    r = {"old": [], "new": []}
    for _ in range(5):
        for name, mod in (("old", old), ("new", new)):
            t = time.perf_counter(); mod.plan_path(m, s, g, **kw); r[name].append(time.perf_counter() - t)
    for name in r: T[name].append(statistics.median(r[name]))
for name, v in T.items():
    print(f"{name}: plan_path median {1e3*statistics.median(v):.3f} ms, p90 {1e3*sorted(v)[int(.9*len(v))]:.3f} ms over {len(v)} searches")
