"""The seven paper runs of ``extended`` per robot, and (``repro``) the
kinematic robot from the multibody robot's fig. 7 S2 poses.

    python suite.py repro,kinematic,multibody
"""
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import probe  # noqa: E402

RUNS = (("fig7_four_squares", 0), ("fig7_four_squares", 1),
        ("fig7_four_squares", 2), ("fig8_u_shapes", 0), ("fig8_u_shapes", 1),
        ("fig9_cluttered_maze", 0), ("fig10_mixed_shapes", 0))
robots = sys.argv[1].split(",")
if "repro" in robots:
    for start in ([2.712, 1.485, 2.192], [2.8, 1.456, 2.5]):
        scn, r = probe.run(start, "kinematic")
        print("repro", start, r.outcome, round(r.sim_time, 1),
              round(r.min_clearance, 3), flush=True)
for robot in robots:
    if robot == "repro":
        continue
    for name, k in RUNS:
        began = time.time()
        scn, r = probe.run(None, robot, name, k)
        print(robot, name, k + 1, r.outcome, round(r.sim_time, 1),
              round(r.path_length, 2), round(r.min_clearance, 3),
              f"{time.time() - began:.0f}s", flush=True)
