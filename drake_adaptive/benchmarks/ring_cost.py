"""What a sensor ring costs a tick: the analytic ring (``SonarRing``), the
SceneGraph ring (``SceneGraphSonarRing``) and ``extended``'s planner step,
for each named ring (``params.SONAR_RINGS``), on one run of a world.

The run is simulated once per ring (``extended``, the ring's readings);
then each part is timed alone on that run's poses and readings: the two
rings measure at every logged pose (the SceneGraph ring at every
``traced_every``-th: it sphere traces in Python), and a fresh planner
steps through the logged (pose, ranges) in order, as in the run. Also
reported: the whole run's CPU time a tick (building and judging it
included), and how far the two
rings' readings lie apart (they should agree within the SceneGraph
ring's tolerance). The parts are CPU times of this process, means over
the poses; the machines are shared, so compare rings timed in one
call.
"""

import dataclasses
import time

import numpy as np

from drake_adaptive.params import ring_names


RING_RANGE = {"laser270": 4.0}
"""``max_range`` (m) a ring is timed at where not the scenario's: a laser
reads farther than a sonar (BARN's laser: 4 m read)."""


def _with_ring(scenario, ring: str):
    sonar = scenario.sonar.with_ring(ring)
    if ring in RING_RANGE:
        sonar = dataclasses.replace(sonar, max_range=RING_RANGE[ring])
    return dataclasses.replace(scenario, sonar=sonar,
                               planner_kind="extended")


def _query(scenario):
    from pydrake.systems.framework import DiagramBuilder
    from drake_adaptive.worlds.multibody import add_scenario_world
    builder = DiagramBuilder()
    _, scene_graph = add_scenario_world(builder, scenario)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    query = scene_graph.get_query_output_port().Eval(
        scene_graph.GetMyContextFromRoot(context))
    # The query refers to the context: keep both with it.
    return query, (diagram, context)


def _per_call_us(function, items) -> float:
    # CPU time of this process: on a shared machine the wall time also
    # counts the waits for a core.
    began = time.process_time()
    for item in items:
        function(item)
    return 1e6 * (time.process_time() - began) / max(len(items), 1)


def _planner_us(scenario, poses, ranges) -> float:
    from drake_adaptive.planners import make_planner
    planner = make_planner("extended", params=scenario.planner,
                           sonar=scenario.sonar, robot=scenario.robot)
    context = planner.CreateDefaultContext()
    planner.get_goal_input_port().FixValue(context, scenario.goal)
    pose_port = planner.get_pose_input_port()
    ranges_port = planner.get_ranges_input_port()
    # One step first: imports and compiled kernels are not counted.
    pose_port.FixValue(context, poses[0])
    ranges_port.FixValue(context, ranges[0])
    planner.ExecuteForcedEvents(context)
    context = planner.CreateDefaultContext()
    planner.get_goal_input_port().FixValue(context, scenario.goal)

    def step(k):
        pose_port.FixValue(context, poses[k])
        ranges_port.FixValue(context, ranges[k])
        planner.ExecuteForcedEvents(context)
    return _per_call_us(step, range(len(poses)))


def ring_cost(scenario, rings=None, *, traced_every: int = 10) -> list:
    """One dict a ring of ``rings`` (default: every named ring):
    ``ring``, ``beams``, ``rays``, ``ticks``, the run's ``outcome``,
    ``sonar_us`` and ``scenegraph_us`` (a reading), ``planner_us`` (a
    step), ``loop_us`` (a tick of the whole run: the analytic ring, the
    planner, the controller, the plant, the logs, the judge) and
    ``agreement_m`` (the
    largest difference of the two rings' readings)."""
    from drake_adaptive.loop.simulate import simulate
    from drake_adaptive.systems.scenegraph_sonar import SceneGraphSonarRing
    from drake_adaptive.systems.sonar import SonarRing
    out = []
    query, keep = _query(scenario)
    for ring in rings or ring_names():
        s = _with_ring(scenario, ring)
        # Once untimed: the first run of a process compiles and loads.
        simulate(s)
        began = time.process_time()
        result = simulate(s)
        loop_cpu = time.process_time() - began
        poses, ranges = result.poses, result.ranges
        ticks = len(poses)
        analytic = SonarRing(obstacles=s.obstacles, sonar=s.sonar)
        traced = SceneGraphSonarRing(sonar=s.sonar)
        sampled = poses[::traced_every]
        traced.measure(query, sampled[0])
        sonar_us = _per_call_us(analytic.measure, poses)
        scenegraph_us = _per_call_us(
            lambda p: traced.measure(query, p), sampled)
        agreement = max(float(np.max(np.abs(
            traced.measure(query, p) - analytic.measure(p))))
            for p in sampled)
        out.append({
            "ring": ring, "beams": len(s.sonar.angles_deg),
            "rays": len(s.sonar.angles_deg) * s.sonar.rays_per_beam,
            "max_range": s.sonar.max_range, "ticks": ticks,
            "outcome": result.row().outcome,
            "sonar_us": round(sonar_us, 1),
            "scenegraph_us": round(scenegraph_us, 1),
            "planner_us": round(_planner_us(s, poses, ranges), 1),
            "loop_us": round(1e6 * loop_cpu / max(ticks, 1), 1),
            "agreement_m": agreement})
    del keep
    return out


def ring_cost_line(row: dict) -> str:
    """``bench --rings``'s line for one ring."""
    return (f"ring {row['ring']:9s} {row['beams']:4d} beams "
            f"{row['rays']:4d} rays  SonarRing {row['sonar_us']:8.1f} us  "
            f"SceneGraphSonarRing {row['scenegraph_us']:9.1f} us  "
            f"extended step {row['planner_us']:8.1f} us  loop "
            f"{row['loop_us']:8.1f} us a tick over {row['ticks']} ticks "
            f"({row['outcome']}; rings agree within "
            f"{row['agreement_m']:.1e} m)")
