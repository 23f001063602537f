"""One paper run of ``extended`` (optionally from another start), its
outcome on stdout and its log in NAME_ROBOT_K.npz. WEDGE_SET='{"d_s_min": 0.1}'
overrides planner fields.

    python probe.py "[2.712, 1.485, 2.192]" kinematic fig7_four_squares
    python probe.py - multibody fig7_four_squares 1
"""
import dataclasses
import json
import os
import sys

import numpy as np

import drake_adaptive as da


def run(start, robot="kinematic", name="fig7_four_squares", k=None,
        t_max=None):
    scn = [s for s in da.paper_scenarios() if s.name == name][0]
    scn.planner_kind = "extended"
    over = json.loads(os.environ.get("WEDGE_SET", "{}"))
    if over:
        scn.planner = dataclasses.replace(scn.planner, **over)
    if start is not None:
        scn.starts = [list(start)]
        k = 0
    return scn, da.simulate(scn, k, robot=robot, t_max=t_max)


if __name__ == "__main__":
    start = json.loads(sys.argv[1]) if sys.argv[1] != "-" else None
    robot, name = sys.argv[2], sys.argv[3]
    k = int(sys.argv[4]) if len(sys.argv) > 4 else None
    scn, r = run(start, robot, name, k)
    print(r.outcome, r.sim_time, r.path_length, r.min_clearance, r.reason)
    np.savez(f"{name}_{robot}_{k}.npz", times=r.times, poses=r.poses,
             modes=r.modes, ranges=r.ranges, wv=r.wheel_velocities)
