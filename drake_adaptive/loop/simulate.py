"""Runs a diagram with Drake's Simulator and judges it (see
:mod:`drake_adaptive.loop.judge`): one start of a scenario
(:func:`simulate`), or every robot of a diagram built with
``add_adaptive_robot`` (:func:`simulate_robots`)."""

import dataclasses
import math
import time
import typing

import numpy as np
from pydrake.systems.analysis import (
    ApplySimulatorConfig, Simulator, SimulatorConfig, SimulatorStatus)
from pydrake.systems.framework import Context

from drake_adaptive.loop.diagram import (
    assemble_diagram, check_scenario_input, check_start_index, robot_system)
from drake_adaptive.loop.judge import (
    OUTCOMES, JudgeCriteria, JudgedRobot, Judge, ObstacleWorld,
    SceneGraphWorld, StuckRule, Verdict)
from drake_adaptive.geometry.obstacles import check_obstacles
from drake_adaptive.loop.robots import LOG_NAMES, AdaptiveRobot
from drake_adaptive.loop.rows import RunRow, thin_path
from drake_adaptive.params import (
    POSITIVE, PlannerParams, argument_error, check_instance, is_sequence,
    number_problem)
from drake_adaptive.worlds.scenario import Scenario

__all__ = ["OUTCOMES", "JudgeCriteria", "RunRow", "SimulationResult",
           "StuckRule", "simulate", "simulate_robots"]


@dataclasses.dataclass
class SimulationResult:
    """What one robot's run did. Arrays are sampled once per planner
    period, before that instant's updates: ``poses[k]`` is the true pose at
    ``times[k]``; ``modes[k]`` and ``wheel_velocities[k]`` are what drove
    the robot *into* that pose; ``ranges[k]`` is the (true) reading the
    planner uses at ``times[k]``, which the ring sampled at ``poses[k - 1]``
    (one period of echo latency, see ``docs/design.md``). So ``reached`` is
    reported at the first sample whose mode is GOAL_REACHED, one period
    after the planner decided it."""

    scenario: str
    start_index: int
    start: list[float]
    goal: list[float]
    outcome: str
    """One of ``OUTCOMES``: reached, missed, collision, stuck, timeout,
    fault."""
    reason: str
    """One line on why the run ended where it did."""
    sim_time: float
    ticks: int
    """Planner periods simulated."""
    path_length: float
    min_clearance: float
    """Smallest distance (m) between the robot's body disk, swept along
    its motion, and any obstacle (or other robot) over the run, judged on
    the true geometry; negative after a collision, inf with nothing
    near."""
    goal_miss: float
    """True distance (m) from the robot to the goal, both as logged at the
    last sample kept."""
    wall_time: float
    end_pose: list[float]
    times: np.ndarray
    poses: np.ndarray
    modes: np.ndarray
    ranges: np.ndarray
    wheel_velocities: np.ndarray
    robot: str = ""
    """The robot's name in a diagram of several (``simulate_robots``)."""
    barn_time: typing.Optional[float] = None
    """BARN's arrival (s): the first sample within the criteria's
    ``barn_goal_radius`` of the goal, no collision before (None: never)."""
    barn_success: bool = False
    """BARN's success rule: arrived by ``barn_time`` within its time
    limit."""
    criteria: JudgeCriteria = None
    """The criteria the run was judged by."""

    @property
    def mean_dv(self) -> float:
        """Wheel smoothness (m/s per tick): the mean |Δv| from one logged
        sample to the next over both applied wheel speeds; nan for a run
        of one sample."""
        return mean_dv(self.wheel_velocities)

    def row(self, *, path: bool = False, **fields) -> RunRow:
        """This run's :class:`~drake_adaptive.loop.rows.RunRow`; ``fields``
        are what the caller knows beyond the run (a batch's ``run_id`` and
        ``world``, a benchmark's ``suite`` and reference) and replace the
        run's own (a benchmark's ``wall_time`` is its whole task's).
        ``path``: keep the thinned driven path (for figures)."""
        values = dict(
            scenario=self.scenario, start_index=self.start_index,
            robot=self.robot, outcome=self.outcome, reason=self.reason,
            sim_time=self.sim_time, ticks=self.ticks,
            path_length=self.path_length, min_clearance=self.min_clearance,
            goal_miss=self.goal_miss, mean_dv=self.mean_dv,
            wall_time=self.wall_time, barn_time=self.barn_time,
            barn_success=self.barn_success, start_pose=tuple(self.start),
            goal=tuple(self.goal), end_pose=tuple(self.end_pose),
            path=thin_path(self.poses[:, :2]) if path else ())
        values.update(fields)
        return RunRow(**values)


def mean_dv(wheel_velocities) -> float:
    """Mean |Δv| (m/s per tick) between consecutive rows [v_r, v_l] of
    ``wheel_velocities``, over both wheels; nan with fewer than two."""
    wheels = np.asarray(wheel_velocities, dtype=float)
    if len(wheels) < 2:
        return math.nan
    return float(np.abs(np.diff(wheels, axis=0)).mean())


def _check_t_max(t_max) -> float:
    if isinstance(t_max, bool):
        # float(True) is 1.0: a switch is no duration.
        raise ValueError(f"t_max must be a number, got {t_max!r}")
    try:
        value = float(t_max)
    except (TypeError, ValueError):
        raise ValueError(f"t_max must be a number, got {t_max!r}") from None
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"t_max must be positive and finite, got {t_max!r}")
    return value


def _checked_context(diagram, context):
    """``context`` if it is a context of ``diagram`` (``ValueError``
    otherwise); None stays None."""
    if context is None:
        return None
    if not isinstance(context, Context):
        raise TypeError(f"context must be a pydrake Context of the diagram, "
                        f"got {type(context).__name__}")
    try:
        diagram.ValidateContext(context)
    except RuntimeError:
        raise ValueError("context: not a context of this diagram (make it "
                         "with diagram.CreateDefaultContext())") from None
    return context


ON_TIME_EVERY = 1.0
"""Simulated seconds between two calls of a run's ``on_time``."""


def _advance(diagram, judge: Judge, t_max: float,
             config: SimulatorConfig = None, context=None, on_time=None):
    """Runs ``diagram`` to ``t_max`` under ``judge``; fills every verdict
    (``fault`` when a system stopped the run, else ``timeout``).
    ``config`` (Drake's SimulatorConfig: integrator, accuracy, real-time
    rate, ...) is applied first when given. ``context`` (checked by
    :func:`_checked_context`): the run starts from a copy of it, so that
    the caller's stays as it was set, for another run. ``on_time(t)`` is
    called every :data:`ON_TIME_EVERY` simulated seconds (the run then
    advances in those steps: every system here is discrete or
    event-driven, so the run is the same, as a test checks)."""
    simulator = Simulator(diagram, None if context is None
                          else context.Clone())
    if config is not None:
        if not isinstance(config, SimulatorConfig):
            raise ValueError(f"simulator_config must be a pydrake "
                             f"SimulatorConfig, got {type(config).__name__}")
        ApplySimulatorConfig(config, simulator)
    simulator.set_monitor(judge)
    began = time.perf_counter()
    try:
        simulator.Initialize()
        if on_time is None:
            status = simulator.AdvanceTo(t_max)
        else:
            status, k = None, 0
            while status is None or (
                    status.reason() != SimulatorStatus.ReturnReason
                    .kReachedTerminationCondition
                    and simulator.get_context().get_time() < t_max):
                k += 1
                status = simulator.AdvanceTo(min(k * ON_TIME_EVERY, t_max))
                on_time(simulator.get_context().get_time())
    except SystemExit as e:
        # A failed Drake internal check: never let it end the interpreter.
        raise RuntimeError(f"Drake stopped the simulation: {e}") from None
    context = simulator.get_context()
    if not judge.decided:
        judge.check(context)
    wall_time = time.perf_counter() - began
    now = context.get_time()
    stopped = (status.reason() == SimulatorStatus.ReturnReason
               .kReachedTerminationCondition and not judge.decided)
    for verdict in judge.verdicts:
        if verdict.outcome is not None:
            continue
        if stopped:
            # Any system's stop, not only the planner's.
            system = status.system()
            name = system.get_name() if system is not None else "a system"
            verdict.outcome, verdict.end_time = "fault", now
            verdict.reason = (f"{name} stopped the run at t = {now:.1f} s: "
                              f"{status.message()}")
        else:
            verdict.outcome, verdict.end_time = "timeout", now
            verdict.reason = f"t_max = {t_max:g} s passed"
    return context, wall_time


def _result(*, name, start_index, robot: JudgedRobot, logs, verdict: Verdict,
            context, wall_time, robot_name="") -> SimulationResult:
    """One robot's result, its logs cut back to the deciding sample (the
    judge's batches run past it)."""
    pose_log, mode_log, ranges_log, wheel_log, goal_log = (
        sink.FindLog(context) for sink in logs)
    times = pose_log.sample_times()
    keep = times <= verdict.end_time + 1e-9
    poses = pose_log.data().T[keep]
    steps = np.diff(poses[:, :2], axis=0)
    goal = goal_log.data().T[keep][-1]
    end = poses[-1]
    return SimulationResult(
        scenario=name, start_index=start_index,
        start=[float(x) for x in poses[0]], goal=[float(x) for x in goal],
        outcome=verdict.outcome, reason=verdict.reason,
        sim_time=verdict.end_time,
        ticks=int(round(verdict.end_time / robot.period)),
        path_length=float(np.hypot(steps[:, 0], steps[:, 1]).sum()),
        min_clearance=float(verdict.min_clearance),
        goal_miss=float(math.hypot(end[0] - goal[0], end[1] - goal[1])),
        wall_time=wall_time, end_pose=[float(x) for x in end],
        times=times[keep].copy(), poses=poses,
        modes=mode_log.data()[0][keep].astype(int),
        ranges=ranges_log.data().T[keep],
        wheel_velocities=wheel_log.data().T[keep], robot=robot_name,
        barn_time=verdict.barn_time, barn_success=verdict.barn_success,
        criteria=robot.criteria)


def _body(robot: AdaptiveRobot, context) -> "RobotParams":
    """The robot parameters the judge takes the body from: those in
    ``context`` (what ``set_params`` set), else the build's."""
    if context is None or robot.build is None:
        return robot.robot_params
    return robot.tunables(context).robot or robot.robot_params


def simulate(scenario: Scenario, start_index: int = 0, *,
             t_max: float = None, stuck: StuckRule = None,
             diagram=None, criteria: JudgeCriteria = None,
             robot: str = "kinematic",
             simulator_config: SimulatorConfig = None, meshcat=None,
             context=None, on_time=None) -> SimulationResult:
    """Simulates one start of ``scenario`` until the object is reached (or
    missed), the robot collides, it stops making progress, a system stops
    the run, or ``t_max`` (default: the scenario's) passes.

    ``diagram`` may be given pre-built (from :func:`build_diagram` for the
    same scenario and start); else it is built for ``robot`` (one of
    ``ROBOTS``: ``"kinematic"`` or ``"multibody"``), shown live in
    ``meshcat`` when given. ``simulator_config`` (a pydrake
    ``SimulatorConfig``) is applied to the Simulator. ``criteria`` (default
    ``JudgeCriteria.for_robot(scenario.robot)``: the robot's body, the
    judge's own goal tolerance, never the planner's) say what the judge
    calls reached and touching. ``context`` (with ``diagram``: a context of
    it you have set, e.g. with ``set_pose``, the planner's
    ``set_tunables``) is where the run starts, the caller's left as it
    was; the default criteria then read the body from the robot the
    planner holds there. The scenario is checked as a file would be,
    ``start_index`` must name a start and ``t_max`` be positive and finite
    (ValueError naming the argument otherwise). ``on_time(t)`` (a
    callable) hears the simulated time every :data:`ON_TIME_EVERY` s, for
    a progress display of a long run."""
    check_scenario_input(scenario)
    if on_time is not None and not callable(on_time):
        raise TypeError(f"simulate: on_time must be a callable of the "
                        f"simulated time, got {type(on_time).__name__}")
    _check_run_arguments("simulate", diagram=diagram, stuck=stuck,
                         criteria=criteria,
                         simulator_config=simulator_config)
    from pydrake.geometry import Meshcat
    check_instance("simulate", "meshcat", meshcat, Meshcat,
                   "a pydrake Meshcat")
    start_index = check_start_index(scenario, start_index)
    t_max = _check_t_max(scenario.t_max if t_max is None else t_max)
    from drake_adaptive.worlds.validation import tick_problem
    if tick_problem(t_max, scenario.planner.dt):
        raise ValueError(f"t_max: {tick_problem(t_max, scenario.planner.dt)}")
    if context is not None and diagram is None:
        raise ValueError("context: give the diagram it belongs to "
                         "(diagram=)")
    # Checked above: assembled without checking again.
    diagram = diagram or assemble_diagram(scenario, start_index,
                                          robot=robot, meshcat=meshcat)
    context = _checked_context(diagram, context)
    missing = [name for name in LOG_NAMES + ("robot",)
               if not diagram.HasSubsystemNamed(name)]
    if missing:
        raise ValueError(f"diagram: has no {', '.join(missing)}: give one "
                         "built by build_diagram(..., log=True)")
    sinks = [diagram.GetSubsystemByName(name) for name in LOG_NAMES]
    body = scenario.robot
    if context is not None and criteria is None:
        planner = robot_system(diagram, "planner")
        tunables = planner.get_tunables(planner.GetMyContextFromRoot(context))
        body = tunables.robot or body
    robot = JudgedRobot(
        name="", pose_log=sinks[0], mode_log=sinks[1], goal_log=sinks[4],
        criteria=criteria or JudgeCriteria.for_robot(body),
        period=scenario.planner.dt)
    world = ObstacleWorld(scenario.obstacles)
    judge = Judge([robot], world=world, stuck=stuck,
                  stop_system=diagram.GetSubsystemByName("robot"))
    context, wall_time = _advance(diagram, judge, t_max, simulator_config,
                                  context, on_time)
    return _result(name=scenario.name, start_index=start_index, robot=robot,
                   logs=sinks, verdict=judge.verdicts[0], context=context,
                   wall_time=wall_time)


def _judged_world(robots, obstacles, body_height):
    """The one choice of the world ``simulate_robots`` judges in, in this
    order: ``obstacles`` when given (None: not given; an empty sequence is
    a world without obstacles); else the SceneGraph the robots share,
    less their own geometry; else the obstacles of the robots' analytic
    sonars (a robot added with none contributes none)."""
    if obstacles is not None:
        return ObstacleWorld(check_obstacles("simulate_robots", obstacles))
    scene_graphs = {id(r.scene_graph): r.scene_graph for r in robots
                    if r.scene_graph is not None}
    if scene_graphs:
        if len(scene_graphs) > 1:
            raise ValueError("robots: all robots must share one SceneGraph")
        # Each robot's own geometry (and a MultibodyPlant robot's floor):
        # AdaptiveRobot.own_geometries, from loop/multibody_robot.py's
        # excluded_geometry_ids for a MultibodyPlant robot.
        own = [i for r in robots for i in r.own_geometries]
        return SceneGraphWorld(next(iter(scene_graphs.values())),
                               excluded=own, height=body_height)
    seen = {}
    for r in robots:
        for obstacle in r.obstacles:
            seen.setdefault(id(obstacle), obstacle)
    return ObstacleWorld(list(seen.values()))


def _planner_period(robot: AdaptiveRobot) -> float:
    """The robot's planner period: its ``planner_params``, else (a robot
    assembled by hand without them) its planner's, else the default, as
    ``AdaptiveRobot.add_logs`` samples its logs."""
    params = robot.planner_params
    if params is None:
        params = getattr(robot.planner, "params", None) or PlannerParams()
    return float(params.dt)


def _check_run_arguments(owner, *, robots=(), diagram=None, stuck=None,
                         criteria=None, simulator_config=None,
                         check_period=5.0, scenario=None) -> list:
    """``TypeError``/``ValueError`` naming the first wrong argument of
    :func:`simulate` or :func:`simulate_robots`; returns ``robots`` as a
    list."""
    from pydrake.systems.framework import Diagram
    if owner == "simulate_robots":
        check_instance(owner, "diagram", diagram, Diagram,
                       "a built pydrake Diagram", optional=False)
        if isinstance(robots, AdaptiveRobot) or not (
                is_sequence(robots) or hasattr(robots, "__next__")):
            raise argument_error(owner, "robots", "a sequence of "
                                 "AdaptiveRobot (from add_adaptive_robot)",
                                 robots)
    else:
        check_instance(owner, "diagram", diagram, Diagram,
                       "a Diagram from build_diagram(..., log=True)")
    check_instance(owner, "stuck", stuck, StuckRule, "a StuckRule")
    if owner == "simulate":
        check_instance(owner, "criteria", criteria, JudgeCriteria,
                       "a JudgeCriteria")
    if simulator_config is not None and not isinstance(
            simulator_config, SimulatorConfig):
        # A ValueError, as it always was.
        raise argument_error(owner, "simulator_config", "a pydrake "
                             "SimulatorConfig (or None)", simulator_config,
                             ValueError)
    problem = number_problem(check_period, POSITIVE)
    if problem:
        raise ValueError(f"{owner}: check_period {problem}")
    return list(robots)


def simulate_robots(diagram, robots: typing.Sequence, *, t_max: float,
                    obstacles=None, stuck: StuckRule = None,
                    check_period: float = 5.0, criteria=None,
                    simulator_config: SimulatorConfig = None,
                    context=None) -> list[SimulationResult]:
    """Simulates a diagram holding several robots and judges each one.

    Build the diagram yourself: add each robot with
    ``add_adaptive_robot(builder, name=..., start=..., goal=...,
    scene_graph=..., log=True)`` (``log=True`` is required: the judge reads
    the logs), add anything else you like, ``builder.Build()``, then pass
    the diagram and the returned :class:`AdaptiveRobot` objects here::

        builder = DiagramBuilder()
        _, scene_graph = add_scenario_world(builder, scenario)  # or SDF
        robots = [add_adaptive_robot(builder, name=f"r{k}", start=s,
                                     goal=g, scene_graph=scene_graph,
                                     log=True)
                  for k, (s, g) in enumerate(zip(starts, goals))]
        results = simulate_robots(builder.Build(), robots, t_max=600.0)

    The run goes on until every robot is decided or ``t_max`` (s) passes;
    ``results[k]`` is robot k's :class:`SimulationResult` (``robot`` is its
    name, ``scenario`` the diagram's name, ``start_index`` k), with its
    logs cut at its own deciding tick. Each robot is judged as
    :func:`simulate` judges one (outcomes in ``OUTCOMES``), and two body
    disks that overlap are a ``collision`` for each robot still undecided
    then. A decided robot stays where it is, as an obstacle to the others.

    The world's true geometry: ``obstacles`` (planar, judged analytically)
    when given; else, when the robots were added with a ``scene_graph``,
    its proximity geometry except the robots' bodies (SDFormat worlds
    included); else the obstacles the robots' analytic sonars were given.
    Every robot must run at one planner period. ``criteria``: one
    :class:`JudgeCriteria` for every robot, one per robot, or None (each
    robot's ``JudgeCriteria.for_robot``). reached/missed use each robot's
    goal as it was logged at each sample; ``goal_miss`` the goal at the
    end. ``simulator_config`` (a pydrake ``SimulatorConfig``) is applied
    to the Simulator.

    ``context``: a context of ``diagram`` you have set (each robot's
    ``set_start``, ``set_goal``, ``set_params``), where the run starts;
    yours is left as it was, for the next run. The default criteria read
    each robot's body from it (``AdaptiveRobot.tunables``)::

        context = diagram.CreateDefaultContext()
        robots[0].set_start(context, [1.0, 2.0, 0.0])
        results = simulate_robots(diagram, robots, t_max=600.0,
                                  context=context)"""
    t_max = _check_t_max(t_max)
    robots = _check_run_arguments(
        "simulate_robots", robots=robots, diagram=diagram, stuck=stuck,
        criteria=criteria, simulator_config=simulator_config,
        check_period=check_period)
    if not robots:
        raise ValueError("robots: give at least one AdaptiveRobot")
    for k, r in enumerate(robots):
        if not isinstance(r, AdaptiveRobot):
            raise TypeError(f"simulate_robots: robots[{k}] must be an "
                            "AdaptiveRobot (from add_adaptive_robot), got "
                            f"{type(r).__name__}")
    names = [r.name for r in robots]
    if len(set(names)) != len(names):
        raise ValueError(f"robots: names must be unique, got {names}")
    for r in robots:
        if r.logs is None:
            raise ValueError(f"robots: robot {r.name!r} has no logs: add it "
                             "with add_adaptive_robot(..., log=True)")
        if not diagram.HasSubsystemNamed((r.diagram or r.plant).get_name()):
            raise ValueError(f"robots: robot {r.name!r} is not in the "
                             "diagram")
    from drake_adaptive.worlds.validation import tick_problem
    problem = tick_problem(t_max, _planner_period(robots[0]))
    if problem:  # The bound simulate() has: no run of 10^10 ticks.
        raise ValueError(f"t_max: {problem}")
    context = _checked_context(diagram, context)
    if context is None:
        # Each robot's start goes in the context (a MultibodyPlant robot's
        # is not its plant's default pose unless it was asked to be).
        context = diagram.CreateDefaultContext()
        for r in robots:
            if r.build is not None:
                r.set_start(context, r.start)
    if criteria is None or isinstance(criteria, JudgeCriteria):
        criteria = [criteria or JudgeCriteria.for_robot(_body(r, context))
                    for r in robots]
    elif not is_sequence(criteria) or not all(
            isinstance(c, JudgeCriteria) for c in criteria):
        raise argument_error("simulate_robots", "criteria", "a "
                             "JudgeCriteria, one per robot, or None",
                             criteria)
    elif len(criteria) != len(robots):
        raise ValueError(f"criteria: one per robot ({len(robots)}), got "
                         f"{len(criteria)}")
    world = _judged_world(robots, obstacles,
                          max(c.body_height for c in criteria))
    judged = [JudgedRobot(
        name=r.name, pose_log=r.logs["pose_log"], mode_log=r.logs["mode_log"],
        goal_log=r.logs["goal_log"], criteria=c, period=_planner_period(r))
        for r, c in zip(robots, criteria)]
    judge = Judge(judged, world=world, stuck=stuck,
                  check_period=check_period, stop_system=robots[0].plant)
    context, wall_time = _advance(diagram, judge, t_max, simulator_config,
                                  context)
    return [_result(name=diagram.get_name(), start_index=k, robot=j,
                    logs=[r.logs[name] for name in LOG_NAMES],
                    verdict=verdict, context=context, wall_time=wall_time,
                    robot_name=r.name)
            for k, (r, j, verdict) in enumerate(zip(robots, judged,
                                                    judge.verdicts))]
