"""A paper run of ``extended`` from another start, with where its least
clearance is (time, pose, mode), for either robot.

    python from_pose.py fig8_u_shapes "[2.935, 3.001, 2.595]" kinematic

The starts in docs/multibody.md are the multibody robot's logged poses a
few seconds before its near-touches; run from them, the kinematic robot
shows whether the near-touch is the physics or the planner's rules.
"""
import json
import sys

import numpy as np

import drake_adaptive as da
from drake_adaptive.geometry.obstacles import ObstacleField

name, start, robot = sys.argv[1], json.loads(sys.argv[2]), sys.argv[3]
scn = [s for s in da.paper_scenarios() if s.name == name][0]
scn.planner_kind = "extended"
scn.starts = [start]
r = da.simulate(scn, 0, robot=robot)
poses = np.asarray(r.poses)
gaps = (ObstacleField(scn.obstacles).signed_distances(poses[:, :2])
        - scn.robot.body_radius)
i = int(np.argmin(gaps))
print(robot, r.outcome, f"{r.sim_time:.1f} s", f"least {r.min_clearance:.3f} m",
      f"at t = {r.times[i]:.1f} s", np.round(poses[i], 3).tolist(),
      f"mode {int(r.modes[i])}")
