"""Checks a scenario before anything is simulated.

Two passes, so that every problem names its file and field:

1. :func:`check_raw` walks the untyped YAML (``yaml_load_file``: dicts,
   lists and a ``_tag`` per tagged obstacle) against the dataclass schema:
   unknown or misspelt keys, wrong types, wrong list lengths. Drake's typed
   loader would stop at the first of these with a bare message such as
   ``AssertionError: [1, 2, 3]``; after this pass it cannot fail.
2. :func:`check_scenario` checks the values of a typed :class:`Scenario`:
   finite numbers, positive sizes, simple polygons, parameters in range, and
   starts and goal in free space. It is also what code that builds a
   Scenario by hand (e.g. :mod:`drake_adaptive.worlds.random_worlds`) calls.

Each problem is a :class:`Problem`, printed as one line
``file: field: what is wrong``. :func:`validate_scenario` raises
:class:`ScenarioValidationError` (a ``ScenarioError``) listing them all.
"""

import dataclasses
import difflib
import math
import os
import typing

import yaml

from drake_adaptive.worlds.geometry import (
    Box, Circle, ObstacleField, Polygon, signed_area)
from drake_adaptive.params import POSITIVE, Range, parameter_problems
from drake_adaptive.worlds.scenario import Scenario, ScenarioError


@dataclasses.dataclass(frozen=True)
class Problem:
    """One thing wrong with a scenario."""

    source: str
    """The file (or a label for a scenario built in code)."""
    field: str
    """Where: e.g. ``obstacles[2].radius``; empty for the file itself."""
    message: str

    def __str__(self):
        where = f"{self.field}: " if self.field else ""
        return f"{self.source}: {where}{self.message}"


class ScenarioValidationError(ScenarioError):
    """Raised with every problem found: ``problems`` lists them, and
    ``str()`` is one line per problem. A ``ScenarioError``."""

    def __init__(self, problems: typing.Sequence[Problem]):
        self.problems = list(problems)
        super().__init__("\n".join(str(p) for p in self.problems))


# --- Pass 1: the untyped YAML against the schema -------------------------

_OBSTACLE_TAGS = {"!Polygon": Polygon, "!Circle": Circle, "!Box": Box}


def load_raw(path: str):
    """The file as untyped YAML data, or a list with the one problem that
    stops it being read."""
    from pydrake.common.yaml import yaml_load_file
    if not os.path.exists(path):
        return None, [Problem(path, "", "no such file")]
    if os.path.isdir(path):
        return None, [Problem(path, "", "is a directory, not a scenario "
                              "file")]
    try:
        raw = yaml_load_file(path)
    except UnicodeDecodeError:
        return None, [Problem(path, "", "not a YAML file (not UTF-8 text)")]
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if (
            mark is not None) else ""
        what = getattr(e, "problem", None) or type(e).__name__
        return None, [Problem(path, "", f"not valid YAML{where}: {what}")]
    except OSError as e:
        return None, [Problem(path, "", f"cannot be read: {e.strerror}")]
    if raw is None:
        return None, [Problem(path, "", "is empty; expected a mapping of "
                              "scenario fields (goal, starts, obstacles, "
                              "...)")]
    if not isinstance(raw, dict):
        return None, [Problem(path, "", "expected a mapping of scenario "
                              f"fields, got {_kind(raw)}")]
    return raw, []


def _kind(value) -> str:
    if value is None:
        return "nothing (null)"
    if isinstance(value, bool):
        return f"a boolean ({value})"
    if isinstance(value, dict):
        tag = value.get("_tag")
        return f"a {tag} mapping" if tag else "a mapping"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    if isinstance(value, str):
        shown = value if len(value) <= 20 else value[:17] + "..."
        return f"text {shown!r}"
    return f"{type(value).__name__} {value!r}"


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


class _RawChecker:
    def __init__(self, source: str):
        self.source = source
        self.problems: list[Problem] = []

    def add(self, field, message):
        self.problems.append(Problem(self.source, field, message))

    def mapping(self, value, schema, field):
        """A mapping whose keys are the fields of dataclass ``schema``."""
        if not isinstance(value, dict):
            self.add(field, f"expected a mapping, got {_kind(value)}")
            return
        fields = {f.name: f for f in dataclasses.fields(schema)}
        hints = typing.get_type_hints(schema)
        for key, item in value.items():
            if key == "_tag":
                continue
            where = f"{field}.{key}" if field else str(key)
            if key not in fields:
                close = difflib.get_close_matches(str(key), fields, n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else (
                    f"; known keys: {', '.join(fields)}")
                self.add(where, f"unknown key{hint}")
                continue
            self.value(item, hints[key], where)

    def value(self, item, hint, field):
        origin = typing.get_origin(hint)
        if hint is float:
            if not _is_number(item):
                self.add(field, f"expected a number, got {_kind(item)}")
        elif hint is int:
            if not isinstance(item, int) or isinstance(item, bool):
                self.add(field, f"expected an integer, got {_kind(item)}")
        elif hint is str:
            if not isinstance(item, str):
                self.add(field, f"expected text, got {_kind(item)}")
        elif hint is bool:
            if not isinstance(item, bool):
                self.add(field, f"expected true or false, got {_kind(item)}")
        elif origin is list:
            (inner,) = typing.get_args(hint)
            if not isinstance(item, list):
                self.add(field, f"expected a list, got {_kind(item)}")
                return
            for k, element in enumerate(item):
                self.value(element, inner, f"{field}[{k}]")
        elif origin is typing.Union:
            self.obstacle(item, field)
        elif dataclasses.is_dataclass(hint):
            self.mapping(item, hint, field)
        else:  # A schema type this checker does not know: let Drake judge.
            pass

    def obstacle(self, item, field):
        if not isinstance(item, dict):
            self.add(field, "expected an obstacle tagged !Polygon, !Circle "
                     f"or !Box, got {_kind(item)}")
            return
        tag = item.get("_tag")
        if tag is None:
            # Drake reads an untagged variant as its first type (and
            # yaml_dump_typed writes polygons so).
            others = sorted(set(item) - {"vertices"})
            if others:
                self.add(field, "an obstacle without a tag is read as a "
                         f"!Polygon, which has no {others[0]!r}; tag it "
                         "!Polygon, !Circle or !Box")
                return
            tag = "!Polygon"
        if tag not in _OBSTACLE_TAGS:
            close = difflib.get_close_matches(tag, _OBSTACLE_TAGS, n=1)
            hint = f" (did you mean {close[0]}?)" if close else ""
            self.add(field, f"unknown obstacle type {tag}{hint}; expected "
                     "!Polygon, !Circle or !Box")
            return
        self.mapping(item, _OBSTACLE_TAGS[tag], field)


def _lengths(raw, checker: _RawChecker):
    """List lengths the typed loader would accept but the model cannot."""
    def length(field, value, n, what):
        if isinstance(value, list) and len(value) != n:
            checker.add(field, f"expected {what} ({n} numbers), got "
                        f"{len(value)}")

    if "goal" not in raw:
        checker.add("goal", "missing: the object position [u, v] is needed")
    else:
        length("goal", raw["goal"], 2, "[u, v]")
    if "starts" not in raw:
        checker.add("starts", "missing: at least one start [u, v, theta] "
                    "is needed")
    elif isinstance(raw["starts"], list):
        if not raw["starts"]:
            checker.add("starts", "empty: at least one start [u, v, theta] "
                        "is needed")
        for k, start in enumerate(raw["starts"]):
            length(f"starts[{k}]", start, 3, "[u, v, theta]")
    workspace = raw.get("workspace")
    if isinstance(workspace, list) and workspace:
        length("workspace", workspace, 4, "[u_min, v_min, u_max, v_max]")
    obstacles = raw.get("obstacles")
    for k, obstacle in enumerate(obstacles if isinstance(
            obstacles, list) else []):
        if not isinstance(obstacle, dict):
            continue
        where = f"obstacles[{k}]"
        tag = obstacle.get("_tag", "!Polygon")
        if tag in ("!Circle", "!Box"):
            length(f"{where}.center", obstacle.get("center"), 2, "[u, v]")
        if tag == "!Box":
            length(f"{where}.size", obstacle.get("size"), 2,
                   "[length, width]")
        if tag == "!Box" and "size" not in obstacle:
            checker.add(f"{where}.size", "missing: a box needs its size")
        if tag == "!Circle" and "radius" not in obstacle:
            checker.add(f"{where}.radius", "missing: a circle needs its "
                        "radius")
        if tag == "!Polygon":
            vertices = obstacle.get("vertices")
            if vertices is None:
                checker.add(f"{where}.vertices", "missing: a polygon needs "
                            "its vertices")
            for j, vertex in enumerate(vertices if isinstance(
                    vertices, list) else []):
                length(f"{where}.vertices[{j}]", vertex, 2, "[u, v]")


def check_raw(raw: dict, source: str) -> list[Problem]:
    """Problems of keys, types and list lengths in untyped scenario data."""
    checker = _RawChecker(source)
    checker.mapping(raw, Scenario, "")
    _lengths(raw, checker)
    return checker.problems


# --- Pass 2: the values of a typed Scenario ------------------------------

# The parameter-range rules live with the parameters (params.py), so that a
# system constructor and a scenario file apply the same rule and message.
_POSITIVE = POSITIVE

def _finite(x) -> bool:
    return isinstance(x, (int, float)) and math.isfinite(x)


class _ValueChecker:
    def __init__(self, source):
        self.source = source
        self.problems: list[Problem] = []

    def add(self, field, message):
        self.problems.append(Problem(self.source, field, message))

    def numbers(self, field, values, n=None, what="") -> bool:
        """Checks a list of ``n`` finite numbers; True when it is one."""
        if not isinstance(values, (list, tuple)):
            self.add(field, f"expected a list, got {_kind(values)}")
            return False
        if n is not None and len(values) != n:
            self.add(field, f"expected {what} ({n} numbers), got "
                     f"{len(values)}")
            return False
        good = True
        for k, x in enumerate(values):
            if not _finite(x):
                self.add(f"{field}[{k}]", f"must be a finite number, got "
                         f"{x!r}")
                good = False
        return good

    def number(self, field, x, allowed: Range = None) -> bool:
        if not _finite(x):
            self.add(field, f"must be a finite number, got {x!r}")
            return False
        message = allowed.violation(x) if allowed else None
        if message:
            self.add(field, f"{message}, got {x:g}")
            return False
        return True


def _segments_cross(p, q, r, s) -> bool:
    """Whether segments pq and rs share a point (touching counts)."""
    def orient(a, b, c):
        value = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
        return 0 if abs(value) < 1e-12 else (1 if value > 0 else -1)

    def on(a, b, c):
        return (min(a[0], b[0]) - 1e-12 <= c[0] <= max(a[0], b[0]) + 1e-12
                and min(a[1], b[1]) - 1e-12 <= c[1] <= max(a[1], b[1]) + 1e-12)

    o1, o2 = orient(p, q, r), orient(p, q, s)
    o3, o4 = orient(r, s, p), orient(r, s, q)
    if o1 != o2 and o3 != o4:
        return True
    return ((o1 == 0 and on(p, q, r)) or (o2 == 0 and on(p, q, s))
            or (o3 == 0 and on(r, s, p)) or (o4 == 0 and on(r, s, q)))


def polygon_problem(vertices) -> typing.Optional[str]:
    """Why ``vertices`` is not a simple polygon, or None."""
    n = len(vertices)
    if n < 3:
        return f"a polygon needs at least 3 vertices, got {n}"
    for k in range(n):
        a, b = vertices[k], vertices[(k + 1) % n]
        if a[0] == b[0] and a[1] == b[1]:
            return f"vertices {k} and {(k + 1) % n} coincide"
    for i in range(n):
        for j in range(i + 1, n):
            if j == i + 1 or (i == 0 and j == n - 1):
                continue  # Neighbours share a vertex.
            if _segments_cross(vertices[i], vertices[(i + 1) % n],
                               vertices[j], vertices[(j + 1) % n]):
                return (f"edges {i} ({i}->{(i + 1) % n}) and {j} "
                        f"({j}->{(j + 1) % n}) cross: the polygon must be "
                        "simple")
    if abs(signed_area(vertices)) < 1e-12:
        return "the polygon has zero area"
    return None


def _check_obstacles(scenario, c: _ValueChecker) -> list:
    """Checks each obstacle; returns the ones fit for distance queries."""
    good = []
    for k, obstacle in enumerate(scenario.obstacles):
        where = f"obstacles[{k}]"
        if isinstance(obstacle, Circle):
            ok = c.numbers(f"{where}.center", obstacle.center, 2, "[u, v]")
            ok &= c.number(f"{where}.radius", obstacle.radius, _POSITIVE)
        elif isinstance(obstacle, Box):
            ok = c.numbers(f"{where}.center", obstacle.center, 2, "[u, v]")
            ok &= c.numbers(f"{where}.size", obstacle.size, 2,
                            "[length, width]")
            if ok:
                for j, x in enumerate(obstacle.size):
                    ok &= c.number(f"{where}.size[{j}]", x, _POSITIVE)
            ok &= c.number(f"{where}.angle", obstacle.angle)
        elif isinstance(obstacle, Polygon):
            ok = isinstance(obstacle.vertices, list)
            if not ok:
                c.add(f"{where}.vertices", "expected a list of [u, v]")
            for j, vertex in enumerate(obstacle.vertices if ok else []):
                ok &= c.numbers(f"{where}.vertices[{j}]", vertex, 2,
                                "[u, v]")
            if ok:
                message = polygon_problem(obstacle.vertices)
                if message:
                    c.add(f"{where}.vertices", message)
                    ok = False
        else:
            c.add(where, f"expected !Polygon, !Circle or !Box, got "
                  f"{type(obstacle).__name__}")
            ok = False
        if ok:
            good.append(obstacle)
    return good


def _check_parameters(scenario, c: _ValueChecker) -> None:
    """The parameter groups' ranges, the sonar angles, the limits between
    parameters and the one loop rate: :func:`params.parameter_problems`."""
    for field, message in parameter_problems(
            robot=scenario.robot, sonar=scenario.sonar,
            planner=scenario.planner, controller=scenario.controller,
            noise=getattr(scenario, "noise", None)):
        c.add(field, message)


def _check_free(scenario, obstacles, c: _ValueChecker, goal_ok, starts_ok):
    """Starts and goal must leave the robot's body clear of every obstacle."""
    if not obstacles:
        return
    field = ObstacleField(obstacles)
    radius = scenario.robot.body_radius
    points = []
    if goal_ok:
        points.append(("goal", scenario.goal[:2], "the object"))
    for k, ok in starts_ok:
        points.append((f"starts[{k}]", scenario.starts[k][:2], "the start"))
    for where, point, what in points:
        d = field.signed_distance(point)
        if d <= 0.0:
            c.add(where, f"{what} ({point[0]:g}, {point[1]:g}) is inside an "
                  "obstacle (or on its boundary)")
        elif d < radius:
            c.add(where, f"{what} ({point[0]:g}, {point[1]:g}) is "
                  f"{d:.3f} m from an obstacle, within one robot radius "
                  f"(robot.body_radius = {radius:g})")


def check_scenario(scenario, source: str = "<scenario>") -> list[Problem]:
    """Problems with the values of a typed scenario (see the module)."""
    c = _ValueChecker(source)
    if not isinstance(scenario.name, str):
        c.add("name", f"expected text, got {_kind(scenario.name)}")
    c.number("t_max", scenario.t_max, _POSITIVE)
    from drake_adaptive.planners import planner_names
    if scenario.planner_kind not in planner_names():
        c.add("planner_kind", f"unknown planner {scenario.planner_kind!r}; "
              f"known: {', '.join(planner_names())}")
    goal_ok = c.numbers("goal", scenario.goal, 2, "[u, v]")
    starts_ok = []
    if not isinstance(scenario.starts, list) or not scenario.starts:
        c.add("starts", "at least one start [u, v, theta] is needed")
    else:
        for k, start in enumerate(scenario.starts):
            if c.numbers(f"starts[{k}]", start, 3, "[u, v, theta]"):
                starts_ok.append((k, True))
    if scenario.workspace:
        if c.numbers("workspace", scenario.workspace, 4,
                     "[u_min, v_min, u_max, v_max]"):
            u0, v0, u1, v1 = scenario.workspace
            if not (u0 < u1 and v0 < v1):
                c.add("workspace", "expected u_min < u_max and v_min < "
                      "v_max")
    obstacles = _check_obstacles(scenario, c)
    _check_parameters(scenario, c)
    if _finite(scenario.robot.body_radius):
        _check_free(scenario, obstacles, c, goal_ok, starts_ok)
    return c.problems


def validate_scenario(scenario, source: str = "<scenario>") -> None:
    """Raises :class:`ScenarioValidationError` if ``scenario`` has any
    problem."""
    problems = check_scenario(scenario, source)
    if problems:
        raise ScenarioValidationError(problems)


def load_and_validate(path) -> Scenario:
    """Reads, checks and loads a scenario file; raises
    :class:`ScenarioValidationError` listing every problem found."""
    from pydrake.common.yaml import yaml_load_typed
    path = os.fspath(path)
    raw, problems = load_raw(path)
    if raw is not None:
        problems = check_raw(raw, path)
    if problems:
        raise ScenarioValidationError(problems)
    try:
        scenario = yaml_load_typed(schema=Scenario, filename=path)
    except Exception as e:  # noqa: BLE001 -- pass 1 should have caught it.
        detail = str(e).strip().splitlines()
        raise ScenarioValidationError([Problem(
            path, "", f"cannot be loaded ({type(e).__name__}: "
            f"{detail[0] if detail else ''})")]) from None
    if not scenario.name:
        scenario.name = os.path.splitext(os.path.basename(path))[0]
    validate_scenario(scenario, path)
    return scenario
