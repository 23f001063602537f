"""Records the real logs that tests/test_judge.py feeds to the judge.

    .venv/bin/python tests/data/judge/record.py

Each world is simulated by a bare Simulator (no judge) past the tick that
decides it, and the true pose and mode logs are saved with the world's
goal, body radius and goal tolerance. The tests pin the deciding ticks of
these files, so they do not move when the planner changes; rerun this
only on purpose (and re-pin).
"""

import os
import sys

import numpy as np
from pydrake.systems.analysis import Simulator

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))
sys.path.insert(0, ROOT)

from drake_adaptive import (  # noqa: E402
    Box, Circle, Scenario, SonarParams, build_diagram, load_scenario)
from drake_adaptive.worlds.random_worlds import (  # noqa: E402
    WorldOptions, noisy, random_world)


def worlds():
    """Name -> (scenario, simulated time)."""
    ring = [Box(center=[3.0, 3.7], size=[1.6, 0.2]),
            Box(center=[3.0, 2.3], size=[1.6, 0.2]),
            Box(center=[2.3, 3.0], size=[0.2, 1.6]),
            Box(center=[3.7, 3.0], size=[0.2, 1.6])]
    return {
        # A paper run: reached at t = 189.6 s.
        "fig8_start0": (load_scenario(os.path.join(
            ROOT, "scenarios", "fig8_u_shapes.yaml")), 200.0),
        # A noisy random world: the planner believes it arrived, the true
        # robot is 0.118 m off (missed).
        "noisy_seed0": (random_world(0, WorldOptions(), noise=noisy(0)),
                        200.0),
        # A post in the sonars' blind gap: driven into (collision).
        "post": (Scenario(name="post", goal=[3.0, 0.0],
                          starts=[[0.0, 0.0, 0.0]],
                          obstacles=[Circle(center=[1.5, 0.0], radius=0.01)],
                          t_max=200.0,
                          sonar=SonarParams(beam_width_deg=0.0)), 60.0),
        # A random world where the robot wanders without coming closer for
        # 400 s, never back at an old pose (stuck by the no-progress rule).
        "no_progress_seed397": (random_world(397, WorldOptions()), 410.0),
        # The object inside a closed ring of walls (stuck by the loop rule).
        "ring": (Scenario(name="ring", goal=[3.0, 3.0],
                          starts=[[0.5, 0.5, 0.0]], obstacles=ring,
                          t_max=1500.0), 450.0),
    }


def record(scenario, t_end):
    diagram = build_diagram(scenario)
    simulator = Simulator(diagram)
    simulator.AdvanceTo(t_end)
    context = simulator.get_context()
    pose = diagram.GetSubsystemByName("pose_log").FindLog(context)
    mode = diagram.GetSubsystemByName("mode_log").FindLog(context)
    return dict(times=pose.sample_times(), poses=pose.data().T,
                modes=mode.data()[0].astype(np.int8),
                goal=np.asarray(scenario.goal, float),
                radius=scenario.robot.body_radius,
                goal_tolerance=scenario.planner.goal_tolerance)


if __name__ == "__main__":
    only = sys.argv[1:]
    for name, (scenario, t_end) in worlds().items():
        if only and name not in only:
            continue
        path = os.path.join(HERE, name + ".npz")
        np.savez_compressed(path, **record(scenario, t_end))
        print("wrote", path)
