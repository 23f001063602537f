"""Records every plan_path call of the extended planner on BARN worlds
(argv[2:]) as inputs (echo cells, start, goal, body, margin, keep_right),
pickled to argv[1]."""
import os
import pickle, sys
import numpy as np
from drake_adaptive.planners import _echo_map, extended
from drake_adaptive.benchmarks.barn import run_barn_world
calls = []
original = extended.plan_path
def recording(echo_map, start, goal, **kw):
    calls.append((echo_map.array().copy(), tuple(map(float, start[:2])),
                  tuple(map(float, goal[:2])), kw))
    return original(echo_map, start, goal, **kw)
extended.plan_path = recording
for k in map(int, sys.argv[2:]):
    r = run_barn_world(os.environ["BARN_DIR"], k, planner="extended",
                       check_reachability=False)
    print(k, r.outcome, len(calls), flush=True)
pickle.dump(calls, open(sys.argv[1], "wb"))
