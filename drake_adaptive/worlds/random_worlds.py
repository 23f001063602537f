"""Seeded random worlds: rectangles, circles, polygons and walls, with a
start and an object placed in free space.

The same seed and :class:`WorldOptions` give the same :class:`Scenario` on
any machine (NumPy's PCG64 generator). :func:`write_scenario` writes one
back as a scenario file, so that a failure found among thousands of worlds
can be replayed with ``drake-adaptive simulate FILE``.
"""

import dataclasses
import math
import os
import re

import numpy as np
from pydrake.common.yaml import yaml_dump_typed

from drake_adaptive.geometry.obstacles import Box, Circle, ObstacleField, Polygon
from drake_adaptive.systems.noise import NoiseParams
from drake_adaptive.worlds.scenario import Scenario
from drake_adaptive.worlds.validation import (
    MAX_COORDINATE, tick_problem, validate_scenario)


@dataclasses.dataclass
class WorldOptions:
    """What a random world may hold. Lengths in metres."""

    size: float = 6.0
    """The world is the square [0, size]²; obstacles' centres lie in it."""
    min_obstacles: int = 2
    max_obstacles: int = 8
    free_margin: float = 0.15
    """Start and object keep the robot body at least this far from every
    obstacle (validation alone asks for one body radius)."""
    min_separation: float = 1.5
    """Least distance between start and object."""
    t_max: float = 1500.0

    def problems(self) -> list[str]:
        """What is wrong with these options, one line each
        (``WorldOptions.<field>: what is wrong``); empty when usable."""
        found = []

        def bad(field, message):
            found.append(f"WorldOptions.{field}: {message}")

        for field in ("size", "free_margin", "min_separation", "t_max"):
            value = getattr(self, field)
            if not (isinstance(value, (int, float)) and math.isfinite(value)):
                bad(field, f"must be a finite number, got {value!r}")
        for field in ("min_obstacles", "max_obstacles"):
            value = getattr(self, field)
            if not isinstance(value, int) or isinstance(value, bool):
                bad(field, f"expected an integer, got {value!r}")
            elif not 0 <= value <= MAX_RANDOM_OBSTACLES:
                bad(field, f"must be in 0...{MAX_RANDOM_OBSTACLES}, got "
                    f"{value}")
        if found:
            return found
        if not 2.0 <= self.size <= MAX_COORDINATE:
            bad("size", f"must be in [2, {MAX_COORDINATE:g}] m, got "
                f"{self.size:g}")
        if self.min_obstacles > self.max_obstacles:
            bad("min_obstacles", f"{self.min_obstacles} is more than "
                f"max_obstacles = {self.max_obstacles}")
        if self.free_margin < 0.0:
            bad("free_margin", f"must be >= 0, got {self.free_margin:g}")
        # Start and object are drawn in [0.3, size - 0.3]².
        farthest = (self.size - 0.6) * math.sqrt(2.0)
        if not 0.0 <= self.min_separation < farthest:
            bad("min_separation", f"must be in [0, {farthest:.3g}) m for a "
                f"{self.size:g} m world, got {self.min_separation:g}")
        if self.t_max <= 0.0:
            bad("t_max", f"must be > 0, got {self.t_max:g}")
        else:
            # The worlds' runs at the planner's default period: refused
            # here, once, not as an error row per world.
            ticks = tick_problem(self.t_max, Scenario().planner.dt)
            if ticks:
                bad("t_max", ticks)
        return found


MAX_RANDOM_OBSTACLES = 1000
"""Most obstacles a random world may ask for. A draw is kept only if a free
start and object fit, so crowded options are refused after
:data:`MAX_ATTEMPTS` draws, which at this bound take seconds, not
minutes (docs/robustness.md, "Random worlds")."""

MAX_ATTEMPTS = 50
"""Draws of obstacles (each with 200 tries of a start and an object) before
:func:`random_world` gives up with :class:`RandomWorldError`: far more
than the options in use need (docs/robustness.md, "Random worlds")."""


class RandomWorldError(ValueError):
    """Options under which no random world can be made (one line)."""


def noisy(seed: int) -> NoiseParams:
    """The noise level the ``random --noise`` command uses, seeded: 1 cm
    range noise, 2 % missed echoes, 1 % odometry step error and 0.01
    rad/√m heading drift."""
    return NoiseParams(range_sigma=0.01, miss_probability=0.02,
                       drift_distance=0.01, drift_heading=0.01,
                       seed=int(seed))


def _box(rng, size):
    return Box(center=rng.uniform(0.3, size - 0.3, 2).tolist(),
               size=rng.uniform(0.2, 1.2, 2).tolist(),
               angle=float(rng.uniform(0.0, math.pi)))


def _wall(rng, size):
    return Box(center=rng.uniform(0.3, size - 0.3, 2).tolist(),
               size=[float(rng.uniform(1.0, 0.5 * size)),
                     float(rng.uniform(0.08, 0.2))],
               angle=float(rng.uniform(0.0, math.pi)))


def _circle(rng, size):
    return Circle(center=rng.uniform(0.3, size - 0.3, 2).tolist(),
                  radius=float(rng.uniform(0.08, 0.5)))


def _polygon(rng, size):
    # Star-shaped about the centre: vertices at increasing angles (at least
    # 20° apart) and positive radii make a simple polygon, convex or not.
    count = int(rng.integers(3, 8))
    while True:
        angles = np.sort(rng.uniform(0.0, 2.0 * math.pi, count))
        gaps = np.diff(np.append(angles, angles[0] + 2.0 * math.pi))
        if gaps.min() > math.radians(20.0) and gaps.max() < math.pi:
            break
    radii = rng.uniform(0.15, 0.7, count)
    center = rng.uniform(0.3, size - 0.3, 2)
    return Polygon(vertices=[
        [float(center[0] + r * math.cos(a)), float(center[1] + r * math.sin(a))]
        for a, r in zip(angles, radii)])


_MAKERS = (_box, _wall, _circle, _polygon)


def random_world(seed: int, options: WorldOptions = None, *,
                 noise: NoiseParams = None) -> Scenario:
    """The random world of ``seed``: one start, one object, and
    min_obstacles..max_obstacles obstacles (they may overlap and may wall
    the object in: the robot must then end ``stuck`` or ``timeout``, never
    in a collision). The start heading is random. ``noise`` is stored in the
    scenario as given (default: none)."""
    options = options or WorldOptions()
    problems = options.problems()
    if problems:
        raise RandomWorldError("; ".join(problems))
    rng = np.random.default_rng(int(seed))
    size = options.size
    body = Scenario().robot.body_radius
    clear = body + options.free_margin
    # Bounded: the draws below are those of the unbounded loop this was,
    # so that every seed's world is the one published in the docs' tables.
    for _ in range(MAX_ATTEMPTS):
        count = int(rng.integers(options.min_obstacles,
                                 options.max_obstacles + 1))
        obstacles = [_MAKERS[int(rng.integers(len(_MAKERS)))](rng, size)
                     for _ in range(count)]
        field = ObstacleField(obstacles)
        for _ in range(200):
            points = rng.uniform(0.3, size - 0.3, (2, 2))
            if math.dist(points[0], points[1]) < options.min_separation:
                continue
            if (field.signed_distances(points) >= clear).all():
                break
        else:
            continue  # No free start and object: draw new obstacles.
        break
    else:
        raise RandomWorldError(
            f"seed {seed}: no free start and object found in "
            f"{MAX_ATTEMPTS} draws of {options.min_obstacles}..."
            f"{options.max_obstacles} obstacles in a {size:g} m square "
            f"(clearance {clear:g} m, separation "
            f"{options.min_separation:g} m): ask for fewer obstacles or a "
            "larger size")
    start, goal = points.tolist()
    scenario = Scenario(
        name=f"random_{seed}",
        description=(f"Random world, seed {seed}, from "
                     f"drake_adaptive.worlds.random_worlds.random_world with "
                     f"{dataclasses.asdict(options)}."),
        goal=goal,
        starts=[[start[0], start[1], float(rng.uniform(-math.pi, math.pi))]],
        obstacles=obstacles, t_max=options.t_max,
        workspace=[0.0, 0.0, size, size],
        noise=noise or NoiseParams())
    validate_scenario(scenario, scenario.name)
    return scenario


def scenario_text(scenario: Scenario) -> str:
    """``scenario`` as scenario-file YAML, every obstacle tagged."""
    # yaml_dump_typed leaves the first alternative of a variant untagged
    # (Polygon, for obstacles); a file a user reads should say what it is.
    return re.sub(r"^- vertices:", "- !Polygon\n  vertices:",
                  yaml_dump_typed(scenario), flags=re.MULTILINE)


def write_scenario(scenario: Scenario, path) -> str:
    """Writes ``scenario`` as a scenario file that :func:`load_scenario`
    reads back to the same scenario; returns the path."""
    path = os.fspath(path)
    text = scenario_text(scenario)
    with open(path, "w") as f:
        f.write(f"# Replay: drake-adaptive simulate {path}\n")
        f.write(text)
    return path
