"""A peer from outside: navground's behaviours (PyPI ``navground``, the
optional extra ``navground``) on the same worlds, with the same robot disk,
judged with the same outcome columns.

What is the same: the body (a disk of the scenario's ``body_radius``,
0.2 m), the wheel speed bound (``v_max`` 0.4 m/s; navground's two-wheel
differential drive with the paper's axle 2b = 0.334 m), the control period
(the planner's Δt = 0.1 s), start, goal and goal tolerance, the obstacles,
t_max, and the judge: every peer run is judged by
:class:`~drake_adaptive.loop.judge.Judge` itself, with the suite's
:class:`~drake_adaptive.loop.judge.JudgeCriteria` — the swept collision
check, the success rule (navground's task done counts as the planner's
GOAL_REACHED, and the true distance must be within the judge's
tolerance), the same :class:`~drake_adaptive.loop.judge.StuckRule` and
BARN's rule.

What differs, and matters when reading the numbers:

- **Sensing.** navground's ``BoundedStateEstimation`` hands the behaviour
  the *exact* disks (centre and radius) and other agents (positions and
  velocities) whose centres lie in the square of ±``SENSING_RANGE`` (1 m)
  round the robot: not a disc, so along a diagonal HL sees disks up to
  √2 · 1 m = 1.41 m away (plus their radius), along the axes 1 m
  (``tests/test_peers.py`` pins both). Walls (boxes and polygons become
  their edges) navground gives whole, at any distance. Static disks are
  bounded only with ``update_static_obstacles`` (without it every disk of
  the world was handed over). Our planners see eight sonar ranges (30°
  cones, 0.65 m) and nothing else.
- **Speed.** navground drives at its optimal speed, v_max; the paper's
  planner steps d_n per Δt. Times to arrive differ by that ratio for
  that reason alone (the numbers: ``docs/comparison/README.md``).
- **Motor.** The peer's wheels change speed at once: it runs without our
  ``robot.a_max`` acceleration bound (``docs/peer_accel.py`` runs HL
  with our motor; ``docs/comparison/README.md``, "what differs").
- **Stuck.** The judge's rules, as for our planners: an agent that
  stands still (or comes back to a pose) for 60 s without coming 1 cm
  closer is stuck by the loop rule, one that wanders for 400 s without
  progress by the no-progress rule (the peer has no self-rotation mode,
  so the spin rule never applies to it).
- navground would resolve contacts itself (push overlapping bodies
  apart, so that the overlap never shows in the sampled poses); that is
  switched off (``World.ignore_collisions``), so a body that overlaps an
  obstacle or another robot stays where its behaviour drove it and our
  judge sees it, as for our own planners.
"""

import math
import time
import typing

import numpy as np

from drake_adaptive.loop.rows import RunRow
from drake_adaptive.mode import Mode
from drake_adaptive.planners import planner_names

BEHAVIORS = {"navground-hl": "HL", "navground-orca": "ORCA",
             "navground-hrvo": "HRVO"}
"""Planner names of the peer, as the benchmark commands take them."""

SENSING_RANGE = 1.0
"""m: the half side of the square (centred on the robot, axis-aligned)
in which navground's ``BoundedStateEstimation`` senses obstacles' and
agents' centres exactly: 1 m along the axes, √2 m = 1.41 m along the
diagonals. Choice: navground's square is kept (and said), not bounded by
a circle in our wrapper, so that the peer runs as navground ships it."""

SAFETY_MARGIN = 0.02
"""m kept between the body and obstacles by the behaviour
(``safety_margin``). navground's default 0 lets HL graze a wall's corner
by a few mm (seen: -6 mm on a box wall): it plans at the control period
and the body overshoots. 2 cm stops that and still leaves room in BARN's
narrowest passable gaps (0.45 m for a 0.4 m body)."""


def available() -> bool:
    """navground can be imported here."""
    try:
        import navground.sim  # noqa: F401
    except ImportError:
        return False
    return True


def benchmark_planners() -> list[str]:
    """The planner kinds (:func:`~drake_adaptive.planners.planner_names`)
    and, where navground is installed, its peers."""
    return planner_names() + (list(BEHAVIORS) if available() else [])


def is_peer(planner: str) -> bool:
    return planner in BEHAVIORS


def _edges(obstacle):
    from drake_adaptive.geometry.obstacles import Circle, as_polygon_or_circle
    shape = as_polygon_or_circle(obstacle)
    if isinstance(shape, Circle):
        return None
    vertices = [tuple(v) for v in shape.vertices]
    return list(zip(vertices, vertices[1:] + vertices[:1]))


def _world(obstacles):
    from navground import sim
    from drake_adaptive.geometry.obstacles import Circle, as_polygon_or_circle
    world = sim.World()
    # Our judge, not navground's contact resolution, decides collisions.
    world.ignore_collisions = True
    for obstacle in obstacles:
        shape = as_polygon_or_circle(obstacle)
        if isinstance(shape, Circle):
            world.add_obstacle(sim.Obstacle(position=tuple(shape.center),
                                            radius=shape.radius))
        else:
            for a, b in _edges(obstacle):
                world.add_wall(sim.Wall(a, b))
    return world


def _agent(behavior: str, scenario, start, goal):
    from navground import core, sim
    robot = scenario.robot
    kinematics = core.kinematics.TwoWheelsDifferentialDriveKinematics(
        max_speed=robot.v_max, wheel_axis=2.0 * robot.half_axle)
    brain = core.Behavior.make_type(BEHAVIORS[behavior])
    brain.optimal_speed = robot.v_max
    brain.safety_margin = SAFETY_MARGIN
    task = sim.tasks.WaypointsTask(
        waypoints=[tuple(goal)], loop=False,
        tolerance=scenario.planner.goal_tolerance)
    # update_static_obstacles: without it navground hands the behaviour
    # every disc of the world, at any distance, and the range bounds only
    # the other agents (seen, navground 0.7: a disc 3 m away was in HL's
    # state). Both ways measured: docs/notes/2026-12-23-peer-sensing-and-
    # cost.md.
    sensing = sim.state_estimations.BoundedStateEstimation(
        range=SENSING_RANGE, update_static_obstacles=True)
    agent = sim.Agent(radius=robot.body_radius, behavior=brain,
                      kinematics=kinematics, task=task,
                      state_estimations=[sensing],
                      control_period=scenario.planner.dt)
    agent.pose = core.Pose2(tuple(start[:2]), float(start[2]))
    return agent


def _wheel_speeds(agent) -> list[float]:
    """The two wheel speeds (m/s) of the agent's last command."""
    from navground import core
    command = agent.last_cmd
    if command.frame != core.Frame.relative:
        command = command.relative(agent.pose)
    return [float(x) for x in agent.kinematics.wheel_speeds(command)]


class _Logs:
    """One agent's samples, as the judge reads ours (pose, mode, goal and
    applied wheel speeds at each control step, the start at t = 0)."""

    def __init__(self, start, goal):
        self.times = [0.0]
        self.poses = [[float(x) for x in start[:3]]]
        self.modes = [int(Mode.MOTION_TRACKING)]
        self.goal = [float(x) for x in goal]
        self.wheels = [[0.0, 0.0]]

    def add(self, t, agent):
        self.times.append(float(t))
        # The judge reads the unwrapped heading (loop/judge.py, turns):
        # navground's may be wrapped, and its agent turns at most
        # 2·v_max·Δt/(2b) = 0.24 rad a step at the paper's values, so the
        # branch nearest the last heading is the one it drove to.
        last = self.poses[-1][2]
        heading = float(agent.orientation)
        heading += 2.0 * math.pi * round((last - heading) / (2.0 * math.pi))
        self.poses.append([float(agent.position[0]),
                           float(agent.position[1]), heading])
        # navground's task is done once within its tolerance: that is the
        # peer saying it arrived, as our planners' GOAL_REACHED.
        self.modes.append(int(Mode.GOAL_REACHED if agent.task.done()
                              else Mode.MOTION_TRACKING))
        self.wheels.append(_wheel_speeds(agent))

    def batch(self, start):
        """Samples from index ``start`` on, as :meth:`Judge.judge_samples`
        takes them."""
        n = len(self.times) - start
        return (np.asarray(self.times[start:]),
                np.asarray(self.poses[start:]),
                np.asarray(self.modes[start:]),
                np.tile(self.goal, (n, 1)))


CHECK_STEPS = 50
"""Samples per judge batch: 5 s at the 0.1 s control period, the monitor's
``check_period`` for our runs."""


def simulate_peers(behavior: str, scenario, pairs, *, t_max: float = None,
                   criteria=None, stuck=None, world_obstacles=None) -> list:
    """Runs one navground agent per (start, goal) in ``pairs`` in the
    scenario's world until each is decided or t_max, and judges each with
    our judge (:class:`~drake_adaptive.loop.judge.Judge`: the same swept
    collision check, success rule, stuck rules and ``criteria``, default
    :func:`~drake_adaptive.benchmarks.suites.suite_criteria`), in
    batches of ``CHECK_STEPS`` samples, as the monitor judges ours. Returns one
    :class:`~drake_adaptive.loop.simulate.SimulationResult` per agent (no
    ranges: the peer has no sonars). An agent whose task is done stands
    still at its goal, an obstacle to the others. ``world_obstacles``:
    the judge's true world when it is not the one the agents sense (the
    scenario's obstacles)."""
    from drake_adaptive.benchmarks.suites import suite_criteria
    from drake_adaptive.loop.judge import (
        Judge, JudgedRobot, ObstacleWorld)
    from drake_adaptive.loop.simulate import SimulationResult
    began = time.perf_counter()
    t_max = scenario.t_max if t_max is None else t_max
    criteria = criteria or suite_criteria(scenario)
    world = _world(scenario.obstacles)
    agents = [_agent(behavior, scenario, s, g) for s, g in pairs]
    for agent in agents:
        world.add_agent(agent)
    dt = scenario.planner.dt
    logs = [_Logs(s, g) for s, g in pairs]
    judged = [JudgedRobot(name=f"r{k}", pose_log=None, mode_log=None,
                          goal_log=None, criteria=criteria, period=dt)
              for k in range(len(pairs))]
    judge = Judge(judged, world=ObstacleWorld(
        scenario.obstacles if world_obstacles is None else world_obstacles),
        stuck=stuck)
    # Judged in batches of CHECK_STEPS samples, as the Simulator monitor
    # judges ours: the deciding sample is the same for any batch size
    # (tests/test_judge.py), and the run is cut back to it.
    seen = 0
    steps = int(math.ceil(t_max / dt - 1e-9))
    for step in range(steps + 1):
        if step:
            world.update(dt)
            for log, agent in zip(logs, agents):
                log.add(world.time, agent)
        if step % CHECK_STEPS == 0 or step == steps:
            if judge.judge_samples([log.batch(seen) for log in logs]):
                break
            seen = len(logs[0].times)
    wall_time = time.perf_counter() - began
    results = []
    for k, (log, verdict, (start, goal)) in enumerate(zip(
            logs, judge.verdicts, pairs)):
        if verdict.outcome is None:
            verdict.outcome, verdict.end_time = "timeout", log.times[-1]
            verdict.reason = f"t_max = {t_max:g} s passed"
        times = np.asarray(log.times)
        keep = times <= verdict.end_time + 1e-9
        poses = np.asarray(log.poses)[keep]
        steps_ = np.diff(poses[:, :2], axis=0)
        end = poses[-1]
        results.append(SimulationResult(
            scenario=scenario.name, start_index=k,
            start=[float(x) for x in start], goal=list(log.goal),
            outcome=verdict.outcome, reason=verdict.reason,
            sim_time=verdict.end_time,
            ticks=int(round(verdict.end_time / dt)),
            path_length=float(np.hypot(steps_[:, 0], steps_[:, 1]).sum()),
            min_clearance=float(verdict.min_clearance),
            goal_miss=float(math.dist(end[:2], log.goal)),
            wall_time=wall_time, end_pose=[float(x) for x in end],
            times=times[keep], poses=poses,
            modes=np.asarray(log.modes)[keep],
            ranges=np.zeros((int(keep.sum()), 0)),
            wheel_velocities=np.asarray(log.wheels)[keep],
            robot=f"r{k}", barn_time=verdict.barn_time,
            barn_success=verdict.barn_success, criteria=criteria))
    return results


def run_peer_scenario(scenario, behavior: str, *, suite: str, world: str,
                      reference_length: float, start_index: int = 0,
                      reach=None, began: float = None) -> RunRow:
    """One navground run of a start of ``scenario`` (``reach``: its
    Reachability, or None); never raises. ``began``: the
    ``time.perf_counter()`` at which the caller began this run (before it
    read the world and its reachability), so that the row's ``wall_time``
    counts what our planners' rows count (world reading, reachability,
    building, simulation, judging: :func:`~drake_adaptive.benchmarks.
    barn_inputs.barn_run`); default now."""
    from drake_adaptive.benchmarks.summary import error_run, from_result
    began = time.perf_counter() if began is None else began
    try:
        start = scenario.starts[start_index]
        (result,) = simulate_peers(behavior, scenario,
                                   [(start, scenario.goal)])
        return from_result(result, suite=suite, world=world,
                           planner=behavior, v_max=scenario.robot.v_max,
                           reference_length=reference_length, began=began,
                           reach=reach)
    except (Exception, SystemExit) as e:  # noqa: BLE001 -- an error row
        return error_run(suite, world, behavior, e, began)


def run_barn_peer(folder: str, index: int, behavior: str,
                  body_radius: float = None,
                  overrides: typing.Sequence[str] = (),
                  check_reachability: bool = True,
                  reach: dict = None) -> RunRow:
    """:func:`~drake_adaptive.benchmarks.barn.run_barn_world` for the peer."""
    from drake_adaptive.benchmarks.barn_inputs import barn_run

    def run(scenario, *, world, reference, reach, began):
        return run_peer_scenario(
            scenario, behavior, suite="barn", world=world,
            reference_length=reference, reach=reach, began=began)
    return barn_run(folder, index, behavior, run, body_radius=body_radius,
                    overrides=overrides,
                    check_reachability=check_reachability, reach=reach)


def run_peer_crossing(robots: int, rotation: int, rotations: int,
                      behavior: str) -> list[RunRow]:
    """:func:`~drake_adaptive.benchmarks.crossing.run_crossing` for the peer:
    navground agents sense one another as exact moving disks."""
    from drake_adaptive.benchmarks.summary import error_run, from_result
    from drake_adaptive.benchmarks.crossing import T_MAX, Crossing
    from drake_adaptive.benchmarks.suites import suite_criteria
    from drake_adaptive.worlds.scenario import Scenario
    crossing = Crossing(robots=robots, rotation=rotation,
                        rotations=rotations)
    began = time.perf_counter()
    try:
        scenario = Scenario(name=crossing.name, t_max=T_MAX)
        pairs = crossing.starts_and_goals()
        criteria = suite_criteria(scenario)
        results = simulate_peers(behavior, scenario, pairs,
                                 criteria=criteria)
        reference = 2.0 * crossing.radius - criteria.goal_tolerance
        return [from_result(result, suite="crossing",
                            world=f"{crossing.name}/r{k}", planner=behavior,
                            v_max=scenario.robot.v_max,
                            reference_length=reference, began=began,
                            reachable=True, certain=True)
                for k, result in enumerate(results)]
    except (Exception, SystemExit) as e:  # noqa: BLE001 -- error rows
        return [error_run("crossing", f"{crossing.name}/r{k}", behavior, e,
                          began) for k in range(robots)]
