"""Scenario files: a world of stationary obstacles, an object and starts.

A scenario is written by hand as YAML and loaded into :class:`Scenario` with
``pydrake.common.yaml.yaml_load_typed``; for example::

    name: fig8_u_shapes
    goal: [3.0, 5.5]
    starts:                 # u, v (m), theta (rad)
      - [3.0, 1.0, 1.5708]
    obstacles:
      - !Polygon {vertices: [[2.0, 2.2], [4.0, 2.2], [4.0, 2.4], [2.0, 2.4]]}
      - !Circle {center: [3.0, 2.4], radius: 0.45}
      - !Box {center: [3.8, 3.9], size: [1.4, 0.3], angle: 0.0}
    t_max: 1500.0           # optional
"""

import dataclasses
import os
import typing

from drake_adaptive.worlds.geometry import Obstacle
from drake_adaptive.systems.noise import NoiseParams
from drake_adaptive.params import (
    ControllerParams, PlannerParams, RobotParams, SonarParams)


class ScenarioError(ValueError):
    """A scenario file that cannot be used; the message names the file and
    the field. :func:`load_scenario` raises its subclass
    ``validation.ScenarioValidationError``, whose ``problems`` list every
    problem found, one line each."""


@dataclasses.dataclass
class Scenario:
    """One world with its object and one or more starting poses."""

    name: str = ""
    """Short name, used in tables and file names."""

    description: str = ""
    """Free text: where the world comes from (e.g. which figure it rebuilds
    and from what)."""

    goal: list[float] = dataclasses.field(default_factory=list)
    """The object position [u_o, v_o] (m)."""

    starts: list[list[float]] = dataclasses.field(default_factory=list)
    """Starting poses [u, v, θ] (m, m, rad, θ CCW from the u axis)."""

    obstacles: list[Obstacle] = dataclasses.field(default_factory=list)
    """Stationary obstacles: ``!Polygon``, ``!Circle`` or ``!Box``."""

    t_max: float = 1500.0
    """Simulated time (s) after which a run that has not ended is a
    ``timeout``."""

    workspace: list[float] = dataclasses.field(default_factory=list)
    """Optional [u_min, v_min, u_max, v_max] (m) for figures; empty: fit the
    obstacles, starts and goal."""

    robot: RobotParams = dataclasses.field(default_factory=RobotParams)
    """Robot parameters; omitted fields keep the paper's values."""

    sonar: SonarParams = dataclasses.field(default_factory=SonarParams)
    """Sonar ring parameters."""

    planner: PlannerParams = dataclasses.field(default_factory=PlannerParams)
    """Planner parameters."""

    planner_kind: str = "paper"
    """Which planner runs (one of ``drake_adaptive.planners.planner_names()``,
    listed by ``drake-adaptive planners``); ``paper`` is Wai & Liu's."""

    controller: ControllerParams = dataclasses.field(
        default_factory=ControllerParams)
    """Controller parameters."""

    noise: NoiseParams = dataclasses.field(default_factory=NoiseParams)
    """Sensor and odometry noise seen by the planner; off by default."""


def load_scenario(path: typing.Union[str, os.PathLike]) -> Scenario:
    """Reads a scenario YAML file and checks it (see
    :mod:`drake_adaptive.worlds.validation`). Raises
    ``validation.ScenarioValidationError`` (a :class:`ScenarioError`) naming
    the file, the field and what is wrong for every problem found."""
    from drake_adaptive.worlds.validation import load_and_validate
    return load_and_validate(path)
