"""Whole reachability() calls, old (/tmp/grid_old) and new interleaved in
one process, alternating which goes first; medians (s)."""
import os
import importlib.util, statistics, sys, time
from drake_adaptive.worlds import reachability as new
from drake_adaptive.worlds.barn import load_barn_scenario
spec = importlib.util.spec_from_file_location("old_r", "/tmp/grid_old/drake_adaptive/worlds/reachability.py")
old = importlib.util.module_from_spec(spec); spec.loader.exec_module(old)
T = {"old": [], "new": []}
s0 = load_barn_scenario(os.environ["BARN_DIR"], 0, body_radius=0.2)
old.reachability(s0); new.reachability(s0)
for n, k in enumerate(map(int, sys.argv[1:])):
    for body in (0.2, 0.335):
        s = load_barn_scenario(os.environ["BARN_DIR"], k, body_radius=body)
        order = (("old", old), ("new", new)) if n % 2 == 0 else (("new", new), ("old", old))
        for name, mod in order:
            t = time.perf_counter(); a = mod.reachability(s); T[name].append(time.perf_counter() - t)
for name, v in T.items():
    print(f"{name}: reachability median {statistics.median(v):.3f} s over {len(v)} calls")
