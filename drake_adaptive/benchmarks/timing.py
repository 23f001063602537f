"""Timing: the paper suite's wall time per control tick and real-time
factor, Drake's own floor for a loop of four trivial Python systems, and
large worlds (load, build, memory, cost per tick). Medians over repeats:
these machines are shared and noisy."""

import dataclasses
import json
import math
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

from drake_adaptive.loop.rows import RunRow
from drake_adaptive.loop.simulate import simulate
from drake_adaptive.worlds.scenario import Scenario


@dataclasses.dataclass
class BenchRow:
    """One start timed over repeats: the run's
    :class:`~drake_adaptive.loop.rows.RunRow` (the last repeat's; every
    repeat is the same deterministic run) and each repeat's wall time.
    Not a run row itself: its numbers are medians over repeats."""

    run: RunRow
    wall_times: list[float]

    @property
    def median_wall_time(self) -> float:
        return statistics.median(self.wall_times)

    @property
    def us_per_tick(self) -> float:
        return 1e6 * self.median_wall_time / max(self.run.ticks, 1)

    @property
    def real_time_factor(self) -> float:
        return self.run.sim_time / self.median_wall_time

    def as_dict(self) -> dict:
        """``bench --json``'s line of this start."""
        return {"scenario": self.run.scenario,
                "start_index": self.run.start_index,
                "outcome": self.run.outcome, "ticks": self.run.ticks,
                "sim_time": round(self.run.sim_time, 3),
                "median_wall_time": round(self.median_wall_time, 6),
                "us_per_tick": round(self.us_per_tick, 2),
                "real_time_factor": round(self.real_time_factor, 1),
                "repeats": len(self.wall_times)}

    def line(self) -> str:
        """The row as ``bench`` prints it; the start is named S1, S2, ... as
        everywhere a person reads it (the JSON keeps ``start_index``)."""
        return (f"{self.run.scenario:22s} S{self.run.start_index + 1:<3d} "
                f"{self.run.outcome:9s} {self.run.ticks:6d} ticks  "
                f"{self.us_per_tick:7.1f} us/tick  "
                f"{self.real_time_factor:7.0f}x real time")


def bench_start(scenario: Scenario, start_index: int,
                repeats: int = 3) -> BenchRow:
    """Simulates one start ``repeats`` times; the simulation's own wall time
    (Simulator.AdvanceTo, excluding diagram construction) is recorded."""
    walls = []
    result = None
    for _ in range(repeats):
        result = simulate(scenario, start_index)
        walls.append(result.wall_time)
    return BenchRow(run=result.row(), wall_times=walls)


# -- Drake's floor -----------------------------------------------------------

def _floor_systems(dt: float):
    """Four trivial LeafSystems with the loop's ports and events: each
    reads its inputs and copies them to its state or output, nothing more."""
    from pydrake.systems.framework import BasicVector, LeafSystem

    class Plant(LeafSystem):
        def __init__(self):
            super().__init__()
            self._wheels = self.DeclareVectorInputPort("wheel_velocities", 2)
            self._pose = self.DeclareDiscreteState(3)
            self._applied = self.DeclareDiscreteState(2)
            self.DeclareStateOutputPort("pose", self._pose)
            self.DeclareStateOutputPort("applied", self._applied)
            self.DeclarePeriodicDiscreteUpdateEvent(dt, 0.0, self._update)

        def _update(self, context, state):
            w = self._wheels.Eval(context)
            state.set_value(self._applied, w)

    class Sonar(LeafSystem):
        def __init__(self):
            super().__init__()
            self._pose = self.DeclareVectorInputPort("pose", 3)
            self._ranges = self.DeclareDiscreteState(8)
            self.DeclareStateOutputPort("ranges", self._ranges)
            self.DeclarePeriodicDiscreteUpdateEvent(dt, 0.0, self._update)
            self.DeclareInitializationDiscreteUpdateEvent(self._update)

        def _update(self, context, state):
            self._pose.Eval(context)

    class Planner(LeafSystem):
        def __init__(self):
            super().__init__()
            self._pose = self.DeclareVectorInputPort("pose", 3)
            self._ranges = self.DeclareVectorInputPort("ranges", 8)
            self._goal = self.DeclareVectorInputPort("goal", 2)
            self._reference = self.DeclareDiscreteState(2)
            self._mode = self.DeclareDiscreteState(1)
            self.DeclareStateOutputPort("reference", self._reference)
            self.DeclareStateOutputPort("mode", self._mode)
            self.DeclarePeriodicUnrestrictedUpdateEvent(dt, 0.0, self._update)

        def _update(self, context, state):
            self._pose.Eval(context)
            self._ranges.Eval(context)
            state.get_mutable_discrete_state(self._reference).set_value(
                self._goal.Eval(context))

    class Controller(LeafSystem):
        def __init__(self):
            super().__init__()
            self._pose = self.DeclareVectorInputPort("pose", 3)
            self._reference = self.DeclareVectorInputPort("reference", 2)
            self._mode = self.DeclareVectorInputPort("mode", 1)
            self._integral = self.DeclareDiscreteState(2)
            self.DeclareVectorOutputPort("wheel_velocities", 2, self._calc)
            self.DeclarePeriodicDiscreteUpdateEvent(dt, 0.0, self._update)

        def _calc(self, context, output: BasicVector):
            self._pose.Eval(context)
            self._mode.Eval(context)
            output.SetFromVector(self._reference.Eval(context))

        def _update(self, context, state):
            state.set_value(self._integral, self._reference.Eval(context))

    return Plant(), Sonar(), Planner(), Controller()


def floor_diagram(dt: float = 0.1, *, log: bool = True):
    """The trivial loop, wired as :func:`diagram.build_diagram` wires the
    real one (with its four loggers when ``log``)."""
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import (
        ConstantVectorSource, LogVectorOutput)
    builder = DiagramBuilder()
    plant, sonar, planner, controller = (
        builder.AddNamedSystem(name, system) for name, system in zip(
            ("plant", "sonar", "planner", "controller"), _floor_systems(dt)))
    goal = builder.AddNamedSystem("goal", ConstantVectorSource([1.0, 2.0]))
    pose = plant.GetOutputPort("pose")
    builder.Connect(pose, sonar.GetInputPort("pose"))
    builder.Connect(pose, planner.GetInputPort("pose"))
    builder.Connect(pose, controller.GetInputPort("pose"))
    builder.Connect(sonar.GetOutputPort("ranges"),
                    planner.GetInputPort("ranges"))
    builder.Connect(goal.get_output_port(), planner.GetInputPort("goal"))
    for port in ("reference", "mode"):
        builder.Connect(planner.GetOutputPort(port),
                        controller.GetInputPort(port))
    builder.Connect(controller.GetOutputPort("wheel_velocities"),
                    plant.GetInputPort("wheel_velocities"))
    if log:
        for port in (pose, planner.GetOutputPort("mode"),
                     sonar.GetOutputPort("ranges"),
                     plant.GetOutputPort("applied")):
            LogVectorOutput(port, builder, publish_period=dt)
    return builder.Build()


def drake_floor(*, dt: float = 0.1, sim_time: float = 100.0,
                repeats: int = 5, log: bool = True) -> float:
    """Median wall time (µs) per tick of :func:`floor_diagram` advanced by
    Drake's Simulator: what any Python model of this loop costs at least."""
    from pydrake.systems.analysis import Simulator
    diagram = floor_diagram(dt, log=log)
    walls = []
    for _ in range(repeats):
        simulator = Simulator(diagram)
        began = time.perf_counter()
        simulator.Initialize()
        simulator.AdvanceTo(sim_time)
        walls.append(time.perf_counter() - began)
    return 1e6 * statistics.median(walls) / round(sim_time / dt)


# -- Large worlds ------------------------------------------------------------

LARGE_CASES = {
    # name: (obstacle count, kind, square side (m), t_max (s))
    "10 circles, 10 m": (10, "circle", 10.0, 300.0),
    "10,000 circles, 316 m": (10_000, "circle", 316.0, 300.0),
    "10 boxes, 10 m": (10, "box", 10.0, 300.0),
    "10,000 boxes, 316 m": (10_000, "box", 316.0, 300.0),
    "800 boxes, 60 m": (800, "box", 60.0, 300.0),
    "3,000 boxes, 116 m, 1,500 s": (3_000, "box", 116.0, 1500.0),
}
"""The large-world benchmark's worlds. The 10-obstacle ones have the same density (0.1 per
m²) as the 10,000 ones, so the sonar meets as much per tick and the ratio
shows what the world's size alone costs; 3,000 boxes in 116 m have the 800
boxes' density (0.22 per m²)."""


def large_world(count: int, kind: str, side: float, t_max: float, *,
                seed: int = 0) -> Scenario:
    """``count`` circles (radius 0.1-0.5 m) or turned boxes (0.2-1 m a
    side) uniformly over a ``side`` square, none within 1.5 m of the start
    or the goal (across the middle, at most 30 m apart)."""
    from drake_adaptive.geometry.obstacles import Box, Circle
    rng = np.random.default_rng(seed)
    span = min(30.0, 0.8 * side)
    start = np.array([(side - span) / 2.0, side / 2.0])
    goal = np.array([(side + span) / 2.0, side / 2.0])
    obstacles = []
    while len(obstacles) < count:
        center = rng.uniform(0.0, side, 2)
        if min(np.hypot(*(center - start)), np.hypot(*(center - goal))) < 1.5:
            continue
        if kind == "circle":
            obstacles.append(Circle(center=center.tolist(),
                                    radius=float(rng.uniform(0.1, 0.5))))
        else:
            obstacles.append(Box(center=center.tolist(),
                                 size=rng.uniform(0.2, 1.0, 2).tolist(),
                                 angle=float(rng.uniform(0.0, math.pi))))
    return Scenario(name=f"large_{kind}_{count}", goal=goal.tolist(),
                    starts=[[*start.tolist(), 0.0]], obstacles=obstacles,
                    t_max=t_max)


def _peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def measure_large_world(name: str) -> dict:
    """One case of :data:`LARGE_CASES` in this process: loading the
    compiled kernels, the scenario file's load (parse and validate) and the
    diagram's build, timed; one run
    without the stuck rule (so a run lasts, unless it ends on the goal or a
    collision), its cost per tick; the peak resident memory before the
    world was touched and after."""
    from drake_adaptive.loop.diagram import build_diagram
    from drake_adaptive.loop.simulate import StuckRule
    from drake_adaptive.systems._kernels import warm_up
    from drake_adaptive.worlds.random_worlds import write_scenario
    from drake_adaptive.worlds.scenario import ScenarioError, load_scenario
    count, kind, side, t_max = LARGE_CASES[name]
    scenario = large_world(count, kind, side, t_max)
    with tempfile.TemporaryDirectory() as folder:
        path = write_scenario(scenario, os.path.join(folder, "world.yaml"))
        rss_before = _peak_rss_mb()
        # numba's compiled kernels (from its cache), once per process.
        began = time.perf_counter()
        warm_up()
        warmed = time.perf_counter()
        refused = None
        try:
            scenario = load_scenario(path)
        except ScenarioError as error:
            # The file reader's bounds (worlds/yaml_file.py) may refuse a world this
            # large; the rest is measured on the world built in memory.
            refused = str(error).splitlines()[0]
        loaded = time.perf_counter()
        diagram = build_diagram(scenario, 0)
        built = time.perf_counter()
    never = StuckRule(window=math.inf, loop_after=math.inf,
                      spin_turns=math.inf)
    result = simulate(scenario, 0, diagram=diagram, stuck=never)
    return {"case": name, "obstacles": count, "side_m": side,
            "kernels_s": round(warmed - began, 3),
            "load_s": round(loaded - warmed, 3), "load_refused": refused,
            "build_s": round(built - loaded, 3),
            "outcome": result.outcome, "sim_time": round(result.sim_time, 1),
            "ticks": result.ticks,
            "us_per_tick": round(1e6 * result.wall_time
                                 / max(result.ticks, 1), 1),
            "rss_before_mb": round(rss_before, 1),
            "rss_peak_mb": round(_peak_rss_mb(), 1)}


def bench_large_world(name: str, repeats: int = 3) -> dict:
    """:func:`measure_large_world` in ``repeats`` fresh processes (so that
    peak memory is this world's alone); medians of each number."""
    runs = []
    for _ in range(repeats):
        done = subprocess.run(
            [sys.executable, "-m", "drake_adaptive.benchmarks.timing", name],
            capture_output=True, text=True)
        if done.returncode:
            raise RuntimeError(f"bench of {name!r} failed: "
                               f"{done.stderr.strip()[-2000:]}")
        runs.append(json.loads(done.stdout.strip().splitlines()[-1]))
    row = dict(runs[-1])
    for key in ("kernels_s", "load_s", "build_s", "us_per_tick", "rss_before_mb",
                "rss_peak_mb"):
        row[key] = statistics.median(r[key] for r in runs)
    row["repeats"] = repeats
    return row


if __name__ == "__main__":
    print(json.dumps(measure_large_world(sys.argv[1])))


# -- The physics loop against its plant ----------------------------------------

def free_heading(scenario: Scenario, start_index: int = 0, *,
                 reach: float = 3.0) -> float:
    """The heading (rad) from ``scenario``'s start along which the robot's
    disc travels farthest (up to ``reach``, m) before it comes within 5 cm
    of an obstacle."""
    from drake_adaptive.geometry.obstacles import ObstacleField
    field = ObstacleField(scenario.obstacles)
    u, v = scenario.starts[start_index][:2]
    margin = scenario.robot.body_radius + 0.05
    steps = np.arange(0.05, reach + 1e-9, 0.05)
    best, best_free = 0.0, -1.0
    for heading in np.linspace(0.0, 2.0 * math.pi, 72, endpoint=False):
        points = np.stack([u + steps * math.cos(heading),
                           v + steps * math.sin(heading)], axis=1)
        blocked = np.nonzero(field.signed_distances(points) < margin)[0]
        free = steps[blocked[0]] if len(blocked) else reach
        if free > best_free:
            best, best_free = float(heading), free
    return best


def plant_alone_diagram(scenario: Scenario, start_index: int = 0, *,
                        wheel_speed: float = 0.04):
    """The multibody robot's world (the scenario's obstacles, the floor,
    the shipped robot in one MultibodyPlant, as ``build_diagram(...,
    robot="multibody")`` builds it) with no loop: a constant desired state
    drives both wheels at ``wheel_speed`` (m/s; the paper's d_n/Δt, the
    speed the loop drives at) through the same PD velocity loops
    (``WheelDriveParams``' damping). What the plant costs by itself.

    **Choice (where it drives).** From the start's position, along
    :func:`free_heading`: driven into an obstacle the robot would push
    against it for the rest of the run, and contact would make the
    reference dearer than the plant under the loop, which keeps its
    distance."""
    from pydrake.multibody.tree import PdControllerGains
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource
    from drake_adaptive.loop.diagram import _multibody_world
    from drake_adaptive.loop.multibody_robot import place, read_wheel_base
    from drake_adaptive.params import WheelDriveParams
    builder = DiagramBuilder()
    plant, scene_graph = _multibody_world(builder, scenario)
    base = read_wheel_base(plant, scene_graph=scene_graph)
    start = scenario.starts[start_index]
    place(plant, base, [start[0], start[1],
                        free_heading(scenario, start_index)])
    instance = base.chassis.model_instance()
    actuators = [plant.get_joint_actuator(i)
                 for i in plant.GetJointActuatorIndices(instance)]
    desired = np.zeros(2 * len(actuators))
    for k, actuator in enumerate(actuators):
        actuator.set_controller_gains(PdControllerGains(
            p=0.0, d=WheelDriveParams().damping))
        for joint, sign in ((base.right_joint, base.signs[0]),
                            (base.left_joint, base.signs[1])):
            if actuator.joint().index() == joint.index():
                desired[len(actuators) + k] = (sign * wheel_speed
                                               / base.wheel_radius)
    source = builder.AddNamedSystem("wheel_command",
                                    ConstantVectorSource(desired))
    builder.Connect(source.get_output_port(),
                    plant.get_desired_state_input_port(instance))
    return builder.Build()


def multibody_cost(scenario: Scenario, start_index: int = 0, *,
                   sim_time: float = 20.0, repeats: int = 5) -> dict:
    """Median wall time (s) of ``sim_time`` simulated seconds of the
    multibody robot's closed loop (``build_diagram(..., robot=
    "multibody")``: plant, pose, drive, sonar, planner, controller,
    loggers) and of :func:`plant_alone_diagram`, each built once and
    advanced by a fresh Simulator per repeat, the two interleaved so that
    a change of load reaches both; and their ratio."""
    from pydrake.systems.analysis import Simulator
    from drake_adaptive.loop.diagram import build_diagram
    diagrams = {"loop": build_diagram(scenario, start_index,
                                      robot="multibody"),
                "plant_alone": plant_alone_diagram(scenario, start_index)}
    walls = {name: [] for name in diagrams}
    for _ in range(repeats):
        for name, diagram in diagrams.items():
            simulator = Simulator(diagram)
            began = time.perf_counter()
            simulator.Initialize()
            simulator.AdvanceTo(sim_time)
            walls[name].append(time.perf_counter() - began)
    medians = {name: statistics.median(w) for name, w in walls.items()}
    return {"sim_time": sim_time, "repeats": repeats,
            "loop_s": medians["loop"],
            "plant_alone_s": medians["plant_alone"],
            "ratio": medians["loop"] / medians["plant_alone"],
            "walls": walls}
