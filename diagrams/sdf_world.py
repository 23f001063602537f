"""Drives the robot through a world loaded from a file, sensing it through
SceneGraph, and shows the run in Meshcat.

The world is an SDFormat file (default: the paper's Fig. 10 world
shipped with the package, ``sdf_world_path("fig10_mixed_shapes")``, written
by ``drake_adaptive.worlds.multibody.write_sdf``) or a scenario YAML (``--scenario``). The robot is added with
``add_adaptive_robot``, so its sonar is a SceneGraphSonarRing.

    .venv/bin/python diagrams/sdf_world.py                # Meshcat, live
    .venv/bin/python diagrams/sdf_world.py --html out/run.html --no-wait
    .venv/bin/python diagrams/sdf_world.py --scenario scenarios/fig9_cluttered_maze.yaml
"""

import argparse
import dataclasses
import math
import sys

import numpy as np
from pydrake.geometry import (
    Meshcat, MeshcatVisualizer, MeshcatVisualizerParams)
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus
from pydrake.systems.primitives import LogVectorOutput

from drake_adaptive import (
    Mode, add_adaptive_robot, add_scenario_world, add_sdf_world,
    load_scenario, sdf_world_path)

DEFAULT_SDF = sdf_world_path("fig10_mixed_shapes")
DEFAULT_START = (0.5, 0.5, math.pi / 4)
DEFAULT_GOAL = (5.0, 5.0)


@dataclasses.dataclass
class Run:
    outcome: str
    """``reached`` or ``timeout``."""
    sim_time: float
    poses: np.ndarray
    """(N, 3) poses sampled every planner period."""
    min_clearance: float
    """Least distance (m) between the body disk and the world's geometry
    over the run (negative: a collision)."""


def build(*, sdf: str = None, scenario: str = None, start=DEFAULT_START,
          goal=DEFAULT_GOAL, meshcat: Meshcat = None,
          publish_period: float = 0.1):
    """The diagram, the robot (an AdaptiveRobot) and the pose log."""
    builder = DiagramBuilder()
    if scenario is not None:
        _, scene_graph = add_scenario_world(builder, load_scenario(scenario))
    else:
        _, scene_graph = add_sdf_world(builder, sdf or DEFAULT_SDF)
    robot = add_adaptive_robot(builder, name="robot", start=start, goal=goal,
                               scene_graph=scene_graph)
    pose_log = LogVectorOutput(robot.pose, builder, publish_period=0.1)
    if meshcat is not None:
        MeshcatVisualizer.AddToBuilder(
            builder, scene_graph, meshcat,
            MeshcatVisualizerParams(publish_period=publish_period))
    diagram = builder.Build()
    return diagram, robot, pose_log, scene_graph


def run(*, t_max: float = 1500.0, meshcat: Meshcat = None, **kwargs) -> Run:
    """Simulates until the goal is reached or ``t_max`` passes."""
    diagram, robot, pose_log, scene_graph = build(meshcat=meshcat, **kwargs)
    simulator = Simulator(diagram)

    def stop_at_goal(root_context):
        mode = robot.mode.Eval(robot.diagram.GetMyContextFromRoot(
            root_context))[0]
        if mode == Mode.GOAL_REACHED:
            return EventStatus.ReachedTermination(diagram, "goal reached")
        return EventStatus.Succeeded()

    simulator.set_monitor(stop_at_goal)
    if meshcat is not None:
        meshcat.StartRecording(set_visualizations_while_recording=False)
    simulator.AdvanceTo(t_max)
    if meshcat is not None:
        meshcat.StopRecording()
        meshcat.PublishRecording()
    context = simulator.get_context()
    reached = robot.mode.Eval(robot.diagram.GetMyContextFromRoot(
        context))[0] == Mode.GOAL_REACHED
    poses = pose_log.FindLog(context).data().T
    query = scene_graph.get_query_output_port().Eval(
        scene_graph.GetMyContextFromRoot(context))
    own = set(robot.body.body_geometry_ids())
    radius = robot.plant.robot.body_radius
    clearance = math.inf
    for u, v, _ in poses:
        for result in query.ComputeSignedDistanceToPoint(
                np.array([u, v, 0.15]), radius + 1.0):
            if result.id_G not in own:
                clearance = min(clearance, result.distance - radius)
    return Run(outcome="reached" if reached else "timeout",
               sim_time=context.get_time(), poses=poses,
               min_clearance=clearance)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    world = parser.add_mutually_exclusive_group()
    world.add_argument("--sdf", help="SDFormat world (default: Fig. 10's)")
    world.add_argument("--scenario", help="scenario YAML instead of SDF")
    parser.add_argument("--start", type=float, nargs=3,
                        default=DEFAULT_START, metavar=("U", "V", "THETA"))
    parser.add_argument("--goal", type=float, nargs=2, default=DEFAULT_GOAL,
                        metavar=("U", "V"))
    parser.add_argument("--t-max", type=float, default=1500.0)
    parser.add_argument("--no-meshcat", action="store_true")
    parser.add_argument("--html", help="write the recorded run here")
    parser.add_argument("--no-wait", action="store_true",
                        help="exit when done instead of keeping Meshcat up")
    args = parser.parse_args(argv)
    meshcat = None if args.no_meshcat else Meshcat()
    result = run(sdf=args.sdf, scenario=args.scenario, start=args.start,
                 goal=args.goal, t_max=args.t_max, meshcat=meshcat)
    print(f"{result.outcome} at t = {result.sim_time:.1f} s, "
          f"min clearance {result.min_clearance:.3f} m")
    if meshcat is not None and args.html:
        with open(args.html, "w") as f:
            f.write(meshcat.StaticHtml())
        print(f"wrote {args.html}")
    if meshcat is not None and not args.no_wait:
        input(f"Meshcat at {meshcat.web_url()}; press Enter to quit. ")
    return 0 if result.outcome == "reached" else 1


if __name__ == "__main__":
    sys.exit(main())
