"""Per BARN world: outcome, time, min clearance and the wheel smoothness (mean and max |Δv| per tick over both wheels, share of ticks with |Δv| > 0.15 m/s), from result.wheel_velocities (docs/planners.md, issue 16).

    .venv/bin/python docs/speed_eval.py 0:300:4 extended [body=R] [FIELD=VALUE ...]
"""
import sys, json, os
import numpy as np
import drake_adaptive as da
from drake_adaptive.worlds.barn import load_barn_scenario
from drake_adaptive.worlds.overrides import apply_overrides

def parse(spec):
    a = [int(x) for x in spec.split(":")]
    return range(*a) if len(a) > 1 else a

worlds = parse(sys.argv[1]); kind = sys.argv[2]
body = None; sets = []
for arg in sys.argv[3:]:
    if arg.startswith("body="): body = float(arg[5:])
    else: sets.append(arg)
rows = []
for k in worlds:
    sc = load_barn_scenario(os.environ["BARN_DIR"], k, body_radius=body)
    sc.planner_kind = kind
    apply_overrides(sc, sets)
    r = da.simulate(sc, 0)
    w = np.asarray(r.wheel_velocities)
    dv = float(np.abs(np.diff(w, axis=0)).mean()) if len(w) > 1 else 0.0
    big = float(np.abs(np.diff(w, axis=0)).max()) if len(w) > 1 else 0.0
    jumps = float((np.abs(np.diff(w, axis=0)) > 0.15).mean()) if len(w) > 1 else 0.0
    rows.append(dict(world=k, outcome=r.outcome, t=r.sim_time, clr=r.min_clearance, dv=dv, dvmax=big, jumps=jumps))
    print(json.dumps(rows[-1]), flush=True)
reached = [x for x in rows if x["outcome"] == "reached"]
print(json.dumps(dict(n=len(rows), reached=len(reached),
      collisions=sum(x["outcome"] == "collision" for x in rows),
      suspect=sum(x["clr"] < 0.01 for x in rows),
      mean_t=np.mean([x["t"] for x in reached]) if reached else None,
      min_clr=min(x["clr"] for x in rows),
      mean_dv=np.mean([x["dv"] for x in rows]),
      max_dv=max(x["dvmax"] for x in rows), jumps=np.mean([x["jumps"] for x in rows]),
      others=[(x["world"], x["outcome"]) for x in rows if x["outcome"] != "reached"])))
