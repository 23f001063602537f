"""Two robots, each with its own goal, in one diagram and one SceneGraph:
their paths cross, they see each other, neither collides, both arrive."""

import math

import numpy as np
from pydrake.geometry import SceneGraph
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus
from pydrake.systems.primitives import LogVectorOutput

from drake_adaptive import Mode, RobotParams, add_adaptive_robot


def test_two_robots_crossing_paths_both_reach_their_goals():
    builder = DiagramBuilder()
    scene_graph = builder.AddSystem(SceneGraph())
    # a runs left to right along v = 2; b runs up along u = 2.5 and reaches
    # the crossing about 15 s after a, so it meets a passing in front of it.
    robots = [
        add_adaptive_robot(builder, name="a", start=[0.5, 2.0, 0.0],
                           goal=[4.5, 2.0], scene_graph=scene_graph),
        add_adaptive_robot(builder, name="b", start=[2.5, -0.6, math.pi / 2],
                           goal=[2.5, 4.0], scene_graph=scene_graph,
                           color=(0.8, 0.3, 0.2, 1.0)),
    ]
    logs = {r.name: [LogVectorOutput(port, builder, publish_period=0.1)
                     for port in (r.pose, r.mode, r.ranges)]
            for r in robots}
    diagram = builder.Build()
    simulator = Simulator(diagram)

    def both_arrived(root_context):
        if all(r.mode.Eval(r.diagram.GetMyContextFromRoot(root_context))[0]
               == Mode.GOAL_REACHED for r in robots):
            return EventStatus.ReachedTermination(diagram, "both arrived")
        return EventStatus.Succeeded()

    simulator.set_monitor(both_arrived)
    simulator.AdvanceTo(600.0)
    context = simulator.get_context()
    assert context.get_time() < 600.0, "the robots did not both arrive"
    data = {name: [log.FindLog(context).data() for log in group]
            for name, group in logs.items()}
    (pose_a, mode_a, ranges_a), (pose_b, mode_b, ranges_b) = (
        data["a"], data["b"])
    for pose, goal in ((pose_a, (4.5, 2.0)), (pose_b, (2.5, 4.0))):
        assert math.dist(pose[:2, -1], goal) <= 0.05
    # No static obstacles: every echo is the other robot. Both saw it, and
    # b had to go round it.
    assert (ranges_a.min(axis=0) < 0.65).any()
    assert (ranges_b.min(axis=0) < 0.65).any()
    assert (mode_b[0] == Mode.OBSTACLE_AVOIDANCE).sum() > 10
    # The two body disks never touch, and their paths did cross.
    gap = np.hypot(pose_a[0] - pose_b[0], pose_a[1] - pose_b[1])
    assert gap.min() > 2 * RobotParams().body_radius
    assert pose_b[1, -1] > 2.0 > pose_b[1, 0]
