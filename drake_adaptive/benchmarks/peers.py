"""A peer from outside: navground's behaviours (PyPI ``navground``, the
optional extra ``navground``) on the same worlds, with the same robot disk,
judged with the same outcome columns.

What is the same: the body (a disk of the scenario's ``body_radius``,
0.2 m), the wheel speed bound (``v_max`` 0.4 m/s; navground's two-wheel
differential drive with the paper's axle 2b = 0.334 m), the control period
(the planner's Δt = 0.1 s), start, goal and goal tolerance, the obstacles,
t_max, and the judge's geometry (collisions are a body overlap on the true
obstacles, checked at every step, here as in
:mod:`~drake_adaptive.loop.simulate`).

What differs, and matters when reading the numbers:

- **Sensing.** navground's ``BoundedStateEstimation`` hands the behaviour
  the *exact* obstacles within 1 m of the robot: every disk as centre and
  radius, every wall as a line segment (boxes and polygons become their
  edges), and other agents with their positions and velocities. Our
  planners see eight sonar ranges (30° cones, 0.65 m) and nothing else.
- **Speed.** navground drives at its optimal speed, 0.4 m/s; the paper's
  planner steps d_n per Δt, 0.04 m/s. Times to arrive differ tenfold for
  that reason alone.
- **Stuck.** navground has no planner memory to loop in; a run is
  ``stuck`` when its best distance to the goal has not improved by 1 cm in
  ``STUCK_WINDOW`` s (the paper's judge uses 400 s at a tenth the speed),
  and ``timeout`` at t_max.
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

from drake_adaptive.benchmarks.summary import BenchmarkRun

BEHAVIORS = {"navground-hl": "HL", "navground-orca": "ORCA",
             "navground-hrvo": "HRVO"}
"""Planner names of the peer, as the benchmark commands take them."""

SENSING_RANGE = 1.0
"""m: the range of navground's exact obstacle sensing."""

STUCK_WINDOW = 60.0
"""s without 1 cm of progress towards the goal: 24 m of driving at
0.4 m/s."""

PROGRESS = 0.01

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
    """The planner kinds and, where navground is installed, its peers."""
    from drake_adaptive.benchmarks.suites import planner_kinds
    return planner_kinds() + (list(BEHAVIORS) if available() else [])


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
    sensing = sim.state_estimations.BoundedStateEstimation(
        range=SENSING_RANGE)
    agent = sim.Agent(radius=robot.body_radius, behavior=brain,
                      kinematics=kinematics, task=task,
                      state_estimations=[sensing],
                      control_period=scenario.planner.dt)
    agent.pose = core.Pose2(tuple(start[:2]), float(start[2]))
    return agent


class _Track:
    """One agent's judge: the same outcome names as ours."""

    def __init__(self, goal, tolerance):
        self.goal, self.tolerance = goal, tolerance
        self.points = []
        self.best, self.best_time = math.inf, 0.0
        self.outcome, self.reason, self.time = None, "", math.nan
        self.min_clearance = math.inf

    def record(self, t, point, clearance):
        if self.outcome is not None:
            return
        self.points.append(point)
        self.min_clearance = min(self.min_clearance, clearance)
        where = f"at t = {t:.1f} s, (u, v) = ({point[0]:.3f}, " \
            f"{point[1]:.3f})"
        d = math.dist(point, self.goal)
        if clearance < 0.0:
            self.outcome = "collision"
            self.reason = "robot body hit an obstacle " + where
        elif d <= self.tolerance:
            self.outcome, self.reason = "reached", "object reached " + where
        elif d < self.best - PROGRESS:
            self.best, self.best_time = d, t
        elif t - self.best_time > STUCK_WINDOW:
            self.outcome = "stuck"
            self.reason = (f"no progress towards the object for "
                           f"{STUCK_WINDOW:g} s {where}; closest was "
                           f"{self.best:.3f} m")
        if self.outcome is not None:
            self.time = t


def simulate_peers(behavior: str, scenario, pairs, *, t_max: float = None
                   ) -> list[_Track]:
    """Runs one navground agent per (start, goal) in ``pairs`` in the
    scenario's world until each is decided or t_max; a decided agent stops
    (an agent whose task is done stands still at its goal, an obstacle to
    the others)."""
    from drake_adaptive.geometry.obstacles import ObstacleField
    t_max = scenario.t_max if t_max is None else t_max
    world = _world(scenario.obstacles)
    agents = [_agent(behavior, scenario, s, g) for s, g in pairs]
    for agent in agents:
        world.add_agent(agent)
    field = ObstacleField(scenario.obstacles)
    radius = scenario.robot.body_radius
    tracks = [_Track(list(g), scenario.planner.goal_tolerance)
              for _, g in pairs]
    dt = scenario.planner.dt
    steps = int(math.ceil(t_max / dt))
    for _ in range(steps):
        world.update(dt)
        t = world.time
        points = np.array([a.position for a in agents], dtype=float)
        clear = (field.signed_distances(points) - radius) if not \
            field.empty else np.full(len(agents), np.inf)
        for k in range(len(agents)):
            for n in range(len(agents)):
                if n != k:
                    gap = math.dist(points[k], points[n]) - 2.0 * radius
                    clear[k] = min(clear[k], gap)
        for track, c, point in zip(tracks, clear, points):
            track.record(t, point.tolist(), float(c))
        if all(track.outcome is not None for track in tracks):
            break
    for track in tracks:
        if track.outcome is None:
            track.outcome, track.time = "timeout", world.time
            track.reason = f"t_max = {t_max:g} s passed"
    return tracks


def _row(track, *, suite, world, planner, start, reference, began,
         reachable=None, certain=None, shortest=math.nan):
    from drake_adaptive.benchmarks.summary import thin_path
    # The track records up to (and with) its deciding sample only.
    keep = np.array([start[:2]] + track.points, dtype=float)
    steps = np.diff(keep, axis=0)
    clearance = track.min_clearance
    return BenchmarkRun(
        suite=suite, world=world, planner=planner, outcome=track.outcome,
        reason=track.reason, sim_time=track.time,
        path_length=float(np.hypot(steps[:, 0], steps[:, 1]).sum()),
        reference_length=reference, shortest_length=shortest,
        min_clearance=clearance,
        reachable=reachable, reachability_certain=certain,
        wall_time=time.perf_counter() - began, path=thin_path(keep))


def run_peer_scenario(scenario, behavior: str, *, suite: str, world: str,
                      reference_length: float, start_index: int = 0,
                      reachable=None, certain=None,
                      shortest_length: float = math.nan) -> BenchmarkRun:
    """One navground run of a start of ``scenario``; never raises."""
    from drake_adaptive.benchmarks.summary import error_run
    began = time.perf_counter()
    try:
        start = scenario.starts[start_index]
        (track,) = simulate_peers(behavior, scenario,
                                  [(start, scenario.goal)])
        return _row(track, suite=suite, world=world, planner=behavior,
                    start=start, reference=reference_length, began=began,
                    reachable=reachable, certain=certain,
                    shortest=shortest_length)
    except (Exception, SystemExit) as e:  # noqa: BLE001 -- an error row
        return error_run(suite, world, behavior, e, began)


def run_barn_peer(folder: str, index: int, behavior: str,
                  body_radius: float = None,
                  overrides: typing.Sequence[str] = (),
                  check_reachability: bool = True,
                  reach: dict = None) -> BenchmarkRun:
    """:func:`~drake_adaptive.benchmarks.barn.run_barn_world` for the peer."""
    from drake_adaptive.benchmarks.barn_inputs import load_barn_inputs
    from drake_adaptive.benchmarks.reach_cache import reach_of
    from drake_adaptive.worlds.barn import barn_world_name
    began = time.perf_counter()
    world = barn_world_name(index)
    try:
        scenario, reference = load_barn_inputs(folder, index, body_radius,
                                               overrides)
        reach = reach_of(scenario, reach, check_reachability)
        return run_peer_scenario(
            scenario, behavior, suite="barn", world=world,
            reference_length=reference,
            reachable=None if reach is None else reach.reachable,
            certain=None if reach is None else reach.certain,
            shortest_length=math.nan if reach is None else
            reach.path_length)
    except (Exception, SystemExit) as e:  # noqa: BLE001 -- an error row
        from drake_adaptive.benchmarks.barn_inputs import barn_error_run
        return barn_error_run(world, behavior, e, began)


def run_peer_crossing(robots: int, rotation: int, rotations: int,
                      behavior: str) -> list[BenchmarkRun]:
    """:func:`~drake_adaptive.benchmarks.crossing.run_crossing` for the peer:
    navground agents sense one another as exact moving disks."""
    from drake_adaptive.benchmarks.summary import error_run
    from drake_adaptive.benchmarks.crossing import T_MAX, Crossing
    from drake_adaptive.worlds.scenario import Scenario
    crossing = Crossing(robots=robots, rotation=rotation,
                        rotations=rotations)
    began = time.perf_counter()
    try:
        scenario = Scenario(name=crossing.name, t_max=T_MAX)
        pairs = crossing.starts_and_goals()
        tracks = simulate_peers(behavior, scenario, pairs)
        reference = 2.0 * crossing.radius - scenario.planner.goal_tolerance
        rows = []
        for k, ((start, _), track) in enumerate(zip(pairs, tracks)):
            rows.append(_row(
                track, suite="crossing", world=f"{crossing.name}/r{k}",
                planner=behavior, start=start, reference=reference,
                began=began, reachable=True, certain=True))
        return rows
    except (Exception, SystemExit) as e:  # noqa: BLE001 -- error rows
        return [error_run("crossing", f"{crossing.name}/r{k}", behavior, e,
                          began) for k in range(robots)]
