"""Scenario files: a world of stationary obstacles, an object and starts.

A scenario is written by hand as YAML and loaded into :class:`Scenario`
(the schema ``pydrake.common.yaml.yaml_load_typed`` reads); for
example::

    name: fig8_u_shapes
    goal: [3.0, 5.5]
    starts:                 # u, v (m), theta (rad)
      - [3.0, 1.0, 1.5708]
    obstacles:
      - !Polygon {vertices: [[2.0, 2.2], [4.0, 2.2], [4.0, 2.4], [2.0, 2.4]]}
      - !Circle {center: [3.0, 2.4], radius: 0.45}
      - !Box {center: [3.8, 3.9], size: [1.4, 0.3], angle: 0.0}
    t_max: 1500.0           # optional

:func:`load_scenario` reads a file in bounded time and memory
(:mod:`~drake_adaptive.worlds.yaml_file`), checks its keys and types
against :class:`Scenario` (:func:`validation.check_raw`), that the fields
a world needs are there, builds the :class:`Scenario`, and checks its
values (:func:`validation.validate_scenario`, which code that builds a
Scenario in Python calls too).

The file is parsed once, by libyaml. The obstacles (all but a few lines of
a large world) are built directly from that checked data
(:func:`obstacle_from_raw`), with Drake's conversions (an integer read as a
float becomes one); everything else is handed to Drake's
``yaml_load_typed``, so that Drake still decides how the parameters and the
rest load. Before, ``yaml_load_typed`` parsed the whole text again with
PyYAML's pure-Python loader: 10,000 circles took 12-26 s to load on a
loaded machine, and the file size and obstacle count were capped to keep
that bounded; now the load is linear in the file and about a second at
10,000 obstacles (``docs/robustness.md`` has the measurements and the
bounds).
"""

import dataclasses
import functools
import os
import typing

import yaml

from drake_adaptive.worlds import validation, yaml_file
from drake_adaptive.worlds.errors import (  # noqa: F401 -- re-exported
    Problem, ScenarioError, ScenarioValidationError)
from drake_adaptive.geometry.obstacles import (
    OBSTACLE_TYPES, Box, Circle, Obstacle, Polygon)
from drake_adaptive.systems.noise import NoiseParams
from drake_adaptive.params import (
    ControllerParams, PlannerParams, RobotParams, SonarParams)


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


_REQUIRED = {
    Circle: {"radius": "a circle needs its radius"},
    Box: {"size": "a box needs its size"},
    Polygon: {"vertices": "a polygon needs its vertices"},
}
"""Obstacle fields without a usable default (Drake would keep 0 or [])."""


def _missing(raw: dict, source: str) -> list[Problem]:
    """Fields a file must give: the schema's defaults (an empty goal, no
    starts, a circle of radius 0) would only be reported later as values,
    without saying that the field was left out."""
    problems = []
    if "goal" not in raw:
        problems.append(Problem(source, "goal", "missing: the object "
                                "position [u, v] is needed"))
    if "starts" not in raw:
        problems.append(Problem(source, "starts", "missing: at least one "
                                "start [u, v, theta] is needed"))
    elif raw["starts"] == []:
        problems.append(Problem(source, "starts", "empty: at least one "
                                "start [u, v, theta] is needed"))
    first = next(iter(OBSTACLE_TYPES))
    obstacles = raw.get("obstacles")
    for k, obstacle in enumerate(obstacles if isinstance(
            obstacles, list) else []):
        if isinstance(obstacle, dict):
            kind = OBSTACLE_TYPES.get(obstacle.get("_tag", first))
            for key, why in _REQUIRED.get(kind, {}).items():
                if key not in obstacle:
                    problems.append(Problem(
                        source, f"obstacles[{k}].{key}", f"missing: {why}"))
    return problems


def _as_float(value):
    return float(value) if type(value) is int else value


def _same(value):
    return value


@functools.lru_cache(maxsize=None)
def _converter(hint):
    """How Drake's ``yaml_load_typed`` converts a value of type ``hint``
    that :func:`validation.check_raw` has accepted: an int for a float
    field becomes a float, lists are new lists. Built once per type (a
    world has tens of thousands of values)."""
    if hint is float:
        return _as_float
    if hint in (str, bool):
        return _same
    if typing.get_origin(hint) is list:
        (inner,) = typing.get_args(hint)
        if inner is float:
            return lambda values: [float(x) if type(x) is int else x
                                   for x in values]
        convert = _converter(inner)
        return lambda values: [convert(x) for x in values]
    # An obstacle field of a type added after this was written: refuse
    # to guess (load_scenario reports it as "cannot be loaded").
    raise TypeError(f"no direct conversion to {hint}")


@functools.lru_cache(maxsize=None)
def _converters(kind) -> dict:
    return {name: _converter(hint)
            for name, hint in typing.get_type_hints(kind).items()}


def obstacle_from_raw(raw: dict) -> Obstacle:
    """One obstacle from its untyped data (a mapping with ``_tag``, or
    without: the first type of :data:`~drake_adaptive.geometry.obstacles.
    Obstacle`, as Drake reads it), which :func:`validation.check_raw` has
    accepted. Fields not given keep their defaults."""
    tag = raw.get("_tag", next(iter(OBSTACLE_TYPES)))
    kind = OBSTACLE_TYPES[tag]
    converters = _converters(kind)
    obstacle = kind()
    for key, value in raw.items():
        if key != "_tag":
            setattr(obstacle, key, converters[key](value))
    return obstacle


_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


def _load_typed(raw: dict) -> Scenario:
    """A :class:`Scenario` from checked untyped data: Drake's
    ``yaml_load_typed`` on everything but the obstacles (written back as
    YAML: a few lines), the obstacles by :func:`obstacle_from_raw`."""
    from pydrake.common.yaml import yaml_load_typed
    rest = {key: value for key, value in raw.items() if key != "obstacles"}
    scenario = yaml_load_typed(schema=Scenario, data=yaml.dump(
        rest, Dumper=_DUMPER, allow_unicode=True))
    if "obstacles" in raw:
        scenario.obstacles = [obstacle_from_raw(item)
                              for item in raw["obstacles"]]
    return scenario


def load_scenario(path: typing.Union[str, os.PathLike]) -> Scenario:
    """Reads a scenario YAML file and checks it (see the module). Raises
    :class:`ScenarioValidationError` (a :class:`ScenarioError`) naming the
    file, the field and what is wrong for every problem found; a file
    without ``name`` is named after the file."""
    if not isinstance(path, (str, bytes, os.PathLike)):
        raise TypeError(f"load_scenario: path must be a file name (a str "
                        f"or os.PathLike), got {type(path).__name__} "
                        f"{path!r}")
    path = os.fspath(path)
    _, raw, problems = yaml_file.read_yaml_file(path)
    if not problems and raw is None:
        problems = [Problem(path, "", "is empty; expected a mapping of "
                            "scenario fields (goal, starts, obstacles, "
                            "...)")]
    elif not problems and not isinstance(raw, dict):
        problems = [Problem(path, "", "expected a mapping of scenario "
                            f"fields, got {validation.describe(raw)}")]
    if not problems:
        raw, problems = validation.expand_ring(raw, path)
    if not problems:
        problems = validation.check_raw(raw, Scenario, path) + _missing(
            raw, path)
    if problems:
        raise ScenarioValidationError(problems)
    try:
        scenario = _load_typed(raw)
    except Exception as e:  # noqa: BLE001 -- the checks above should
        # have caught it; Drake's message names no file: add it.
        detail = str(e).strip().splitlines()
        raise ScenarioValidationError([Problem(
            path, "", f"cannot be loaded ({type(e).__name__}: "
            f"{detail[0] if detail else ''})")]) from None
    if not scenario.name:
        scenario.name = os.path.splitext(os.path.basename(path))[0]
    # check_raw has passed on this very data: only the values are left.
    validation.validate_scenario(scenario, path, schema_checked=True)
    return scenario
