"""Reachability of BARN worlds 0:300:4 at bodies 0.2 and 0.335, with the
time of each call (median printed), as JSON lines."""
import os
import json, sys, time, statistics
from drake_adaptive.worlds.barn import load_barn_scenario
from drake_adaptive.worlds.reachability import reachability
out = open(sys.argv[1], "w")
times = []
for body in (0.2, 0.335):
    for k in range(int(sys.argv[2]) if len(sys.argv) > 2 else 0, 300, 4):
        try:
            s = load_barn_scenario(os.environ["BARN_DIR"], k, body_radius=body)
        except Exception as e:
            out.write(json.dumps({"world": k, "body": body, "error": str(e)[:80]}) + "\n")
            continue
        t = time.perf_counter()
        a = reachability(s)
        dt = time.perf_counter() - t
        times.append(dt)
        out.write(json.dumps({"world": k, "body": body, "reachable": a.reachable,
                              "optimistic": a.optimistic, "certain": a.certain,
                              "resolution": a.resolution,
                              "length": repr(a.path_length), "time": dt}) + "\n")
        out.flush()
print("median", statistics.median(times), "n", len(times))
