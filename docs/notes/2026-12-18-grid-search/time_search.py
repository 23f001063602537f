"""Times plan_path on the recorded calls (median of 5 repeats each) and
dumps the plans to argv[2] for comparing trees."""
import math, pickle, statistics, sys, time
import numpy as np
from drake_adaptive.planners import _echo_map as em
calls = pickle.load(open(sys.argv[1], "rb"))
maps = [em.EchoMap.of_cells(map(tuple, c.tolist())) for c, *_ in calls]
for m in maps:
    m.array()
plan = lambda k: em.plan_path(maps[k], calls[k][1], calls[k][2], **calls[k][3])
for k in range(len(calls)):
    plan(k)  # compile / load
out, per = [], []
for k in range(len(calls)):
    ts = []
    for _ in range(5):
        t = time.perf_counter(); p = plan(k); ts.append(time.perf_counter() - t)
    per.append(statistics.median(ts))
    out.append(None if p is None else (p.path.copy(), p.clearance.copy()))
pickle.dump(out, open(sys.argv[2], "wb"))
grid = [0 if p is None else p[1].size for p in out]
print(f"plan_path median {1e3*statistics.median(per):.3f} ms, mean {1e3*statistics.mean(per):.3f} ms,"
      f" p90 {1e3*sorted(per)[int(0.9*len(per))]:.3f} ms over {len(per)} calls; grid cells median {statistics.median(grid)}")
