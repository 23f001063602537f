"""Checks of a scenario, from a file or built in Python, before anything is
simulated. Every problem is one line ``source: field: what is wrong``.

Two passes, both driven by the :class:`~drake_adaptive.worlds.scenario.
Scenario` dataclass and both run on files and on in-memory scenarios alike:

1. :func:`check_raw`, the schema: untyped data (a file's YAML, or an
   in-memory scenario seen through :func:`as_raw`) against the dataclass
   type hints: unknown or misspelt keys, wrong types, integers too large
   for a float, lists too long to check in bounded time.
2. :func:`check_scenario`, the values: finite numbers, positive sizes,
   simple polygons, parameters in range, coordinates in
   bounds, list lengths, and starts and goal in free space.

Why a hand-written schema pass when ``yaml_load_typed`` checks types: what
pydrake 1.51.1 reports for each kind of mistake (pinned by
``tests/test_validation.py::test_drake_messages_are_still_bare``, which
fails when Drake improves so that this pass can shrink):

=============================  ===============================================
``planner: {dn: 1}``           ``RuntimeError: The fields ['dn'] were unknown
                               to the schema`` (no path, no suggestion)
``goal: here``                 ``ValueError: could not convert string to
                               float: 'h'`` (no field)
``robot: 3``                   ``AssertionError: 3``
``obstacles: [[1, 2, 3]]``     ``AssertionError: [1, 2, 3]``
``t_max: true``                ``Expected a <class 'float'> value for 't_max'
                               but instead got yaml data of type <class
                               'bool'> (True)`` (leaf name only: ``period``
                               is in sonar and controller)
``d_n: '0.004'``               accepted silently as a number
``!Boxx {...}``                a tuple of three class reprs, field ``'_'``
``rays_per_beam: 1e400 int``   accepted (then ``OverflowError`` downstream)
=============================  ===============================================

No Drake message names the path of the field, so every type rule stays
here; Drake's ``yaml_load_typed`` still does the loading, and should it
refuse what this pass let through, its message is wrapped with the file
name (:func:`~drake_adaptive.worlds.scenario.load_scenario`).

Bounds, chosen so that checking and simulating any accepted scenario stay
within seconds and a few hundred MB (see :data:`MAX_COORDINATE`,
:data:`MAX_OBSTACLES`, ...). The YAML reader's own
limits (file size, nesting, special files, duplicate keys) are in
:mod:`~drake_adaptive.worlds.yaml_file`.

This module does not import the scenario module (which imports it):
schemas are passed in (``type(scenario)``).
"""

import dataclasses
import difflib
import functools
import logging
import math
import typing

from drake_adaptive.worlds.errors import (  # noqa: F401 -- re-exported
    Problem, ScenarioError, ScenarioValidationError)
from drake_adaptive.geometry.obstacles import (  # noqa: F401 -- re-exported
    OBSTACLE_TAGS_TEXT, OBSTACLE_TYPES, Box, Circle, ObstacleField, Polygon,
    polygon_problem)
from drake_adaptive.params import (
    POSITIVE, ControllerParams, PlannerParams, Range, RobotParams,
    SonarParams, parameter_problems, ring_fields)

_log = logging.getLogger("drake_adaptive.worlds")

MAX_COORDINATE = 1e7
"""|u|, |v| <= 10,000 km for every start, goal, centre, vertex and
workspace corner, and sizes and radii at most as large. Chosen for
arithmetic, not memory: since the R-tree broad phase, memory does not grow
with a world's extent (``tests/test_broadphase.py`` runs obstacles 1e6 m
apart in a few MB), so no extent bound is needed. Within 1e7 m float64
keeps steps of 2e-9 m, far below the planner's millimetre tolerances;
beyond, -1e308 as a start gave ``OverflowError`` and 1e308 as a goal a
false ``stuck``."""

MAX_OBSTACLES = 20_000
"""Obstacles per scenario (a BARN world has about 300; the large-world
benchmark's 10,000). Was 5,000 while Drake's pure-Python parse of the whole file
set the load time; the load is now linear in the file (see
:mod:`~drake_adaptive.worlds.scenario`) and the worst file measured in
``docs/robustness.md``."""

MAX_TICKS = 1_000_000
"""Most planner periods in one run, ``t_max / planner.dt``: the paper's
runs take 15,000 (1500 s at 0.1 s), a BARN run at 0.02 s 75,000. Without
it ``planner.dt: 1e-9`` asked for 3×10^10 ticks."""

MAX_STARTS = 1000
"""Starts per scenario."""

MAX_POLYGON_VERTICES = 1000
"""Vertices per polygon; the simplicity check is quadratic in them."""

MAX_TOTAL_VERTICES = 100_000
"""Vertices of all polygons together (20,000 boxes, which are not
polygons in a file, have 80,000 corners). With the 4 MiB file cap alone,
7,445 polygons of 31 vertices (231,000 vertices) passed and took 12.5 s of
CPU and 628 MB to load; see ``docs/robustness.md`` for the worst file
within this bound."""

MAX_POLYGON_PAIRS = 20_000_000
"""The sum over polygons of their vertex count squared: the work of the
simplicity check (:func:`~drake_adaptive.geometry.obstacles.polygon_problem`
tests each edge against every later one), 20 polygons of 1,000 vertices
or 20,000 of 31. With the 4 MiB file cap alone, 246 polygons of 1,000
vertices would pass and take minutes to check; at this bound the worst
file measured is in ``docs/robustness.md``."""

MAX_INTEGER = 2 ** 63
"""Integers beyond ±2⁶³ are refused before any arithmetic (a 400-digit
``rays_per_beam`` or ``noise.seed`` overflowed a float)."""

HEADING_WARNING = 2.0 * math.pi
"""A start heading beyond ±2π is allowed (it is an angle) but warned
about: headings are radians, and 90 is more likely meant as degrees."""


# --- Pass 1: untyped data against the dataclass schema -------------------

def describe(value) -> str:
    """A value as a message shows it: ``text 'here'``, ``a list of 3``."""
    if value is None:
        return "nothing (null)"
    if isinstance(value, bool):
        return f"a boolean ({value})"
    if isinstance(value, dict):
        tag = value.get("_tag")
        return f"a {tag} mapping" if tag else "a mapping"
    if isinstance(value, (list, tuple)):
        return f"a list of {len(value)}"
    if isinstance(value, str):
        shown = value if len(value) <= 20 else value[:17] + "..."
        return f"text {shown!r}"
    if isinstance(value, int) and abs(value) >= MAX_INTEGER:
        return f"an integer of {len(str(abs(value)))} digits"
    shown = repr(value)
    shown = shown if len(shown) <= 40 else shown[:37] + "..."
    return f"{type(value).__name__} {shown}"


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


@functools.lru_cache(maxsize=None)
def _schema(schema):
    """Field names and type hints of dataclass ``schema`` (computed once:
    ``get_type_hints`` is slow, and a world may have 5,000 obstacles)."""
    return ({f.name for f in dataclasses.fields(schema)},
            typing.get_type_hints(schema))


class _RawChecker:
    def __init__(self, source: str):
        self.source = source
        self.problems: list[Problem] = []

    def add(self, field, message):
        self.problems.append(Problem(self.source, field, message))

    def mapping(self, value, schema, field):
        """A mapping whose keys are the fields of dataclass ``schema``."""
        if not isinstance(value, dict):
            self.add(field, f"expected a mapping, got {describe(value)}")
            return
        fields, hints = _schema(schema)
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
        if isinstance(item, int) and not isinstance(item, bool) and (
                abs(item) >= MAX_INTEGER):
            self.add(field, f"an integer of {len(str(abs(item)))} digits "
                     f"is too large (at most ±2^63)")
        elif hint is float:
            if not _is_number(item):
                self.add(field, f"expected a number, got {describe(item)}")
        elif hint is int:
            if not isinstance(item, int) or isinstance(item, bool):
                self.add(field, f"expected an integer, got {describe(item)}")
        elif hint is str:
            if not isinstance(item, str):
                self.add(field, f"expected text, got {describe(item)}")
        elif hint is bool:
            if not isinstance(item, bool):
                self.add(field, f"expected true or false, got {describe(item)}")
        elif origin is list:
            (inner,) = typing.get_args(hint)
            if not isinstance(item, (list, tuple)):
                self.add(field, f"expected a list, got {describe(item)}")
                return
            if inner is float and all(type(x) is float for x in item):
                return  # Nothing to report (most lists of a large world).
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
            self.add(field, f"expected an obstacle tagged "
                     f"{OBSTACLE_TAGS_TEXT}, got {describe(item)}")
            return
        tag = item.get("_tag")
        first = next(iter(OBSTACLE_TYPES))
        if tag is None:
            # Drake reads an untagged variant as its first type (and
            # yaml_dump_typed writes polygons so).
            known = {f.name for f in dataclasses.fields(
                OBSTACLE_TYPES[first])}
            others = sorted(set(item) - known)
            if others:
                self.add(field, f"an obstacle without a tag is read as a "
                         f"{first}, which has no {others[0]!r}; tag it "
                         f"{OBSTACLE_TAGS_TEXT}")
                return
            tag = first
        if tag not in OBSTACLE_TYPES:
            close = difflib.get_close_matches(tag, OBSTACLE_TYPES, n=1)
            hint = f" (did you mean {close[0]}?)" if close else ""
            self.add(field, f"unknown obstacle type {tag}{hint}; expected "
                     f"{OBSTACLE_TAGS_TEXT}")
            return
        self.mapping(item, OBSTACLE_TYPES[tag], field)


def _check_counts(raw, checker: _RawChecker):
    """List lengths that bound the time of every later check (and of
    Drake's parse of a file): obstacles, starts, vertices per polygon."""
    def count(field, values, most, what):
        if isinstance(values, (list, tuple)) and len(values) > most:
            checker.add(field, f"{len(values):,} {what}, more than the "
                        f"{most:,} allowed")
            return False
        return True

    count("starts", raw.get("starts"), MAX_STARTS, "starts")
    obstacles = raw.get("obstacles")
    if count("obstacles", obstacles, MAX_OBSTACLES, "obstacles") and (
            isinstance(obstacles, (list, tuple))):
        pairs = total = 0
        for k, obstacle in enumerate(obstacles):
            if isinstance(obstacle, dict):
                vertices = obstacle.get("vertices")
                if count(f"obstacles[{k}].vertices", vertices,
                         MAX_POLYGON_VERTICES, "vertices") and isinstance(
                             vertices, (list, tuple)):
                    pairs += len(vertices) ** 2
                    total += len(vertices)
        if total > MAX_TOTAL_VERTICES and not checker.problems:
            checker.add("obstacles", f"the polygons have {total:,} "
                        f"vertices in all, more than the "
                        f"{MAX_TOTAL_VERTICES:,} allowed")
        elif pairs > MAX_POLYGON_PAIRS and not checker.problems:
            checker.add("obstacles", f"the polygons' simplicity check "
                        f"would test {pairs:,} vertex pairs (the sum of "
                        "each polygon's vertex count squared), more than "
                        f"the {MAX_POLYGON_PAIRS:,} allowed: use fewer or "
                        "simpler polygons")


RING_KEY = "ring"
"""A scenario file's ``sonar: {ring: NAME}`` names a ring
(``params.SONAR_RINGS``) in place of its fields."""


def expand_ring(raw, source: str) -> tuple:
    """(raw, problems): a file's untyped data with ``sonar.ring`` replaced
    by the named ring's fields (the other ``sonar`` fields kept), before
    the schema pass. A ring given beside one of the fields it sets is a
    problem (which should win is not clear), as is an unknown name."""
    sonar = raw.get("sonar") if isinstance(raw, dict) else None
    if not isinstance(sonar, dict) or RING_KEY not in sonar:
        return raw, []
    field = f"sonar.{RING_KEY}"
    try:
        fields = ring_fields(sonar[RING_KEY])
    except ValueError as e:
        return raw, [Problem(source, field, str(e))]
    both = [key for key in fields if key in sonar]
    if both:
        return raw, [Problem(source, field, f"the ring sets {', '.join(both)}"
                             "; give the ring or those fields, not both")]
    rest = {key: value for key, value in sonar.items() if key != RING_KEY}
    return {**raw, "sonar": {**rest, **fields}}, []


def check_raw(raw, schema, source: str) -> list[Problem]:
    """Problems of keys, types and list counts in untyped data ``raw``
    (dicts, lists, scalars, ``_tag`` on obstacles) read as dataclass
    ``schema``."""
    checker = _RawChecker(source)
    if isinstance(raw, dict):
        _check_counts(raw, checker)
    if checker.problems:  # Too long to walk.
        return checker.problems
    checker.mapping(raw, schema, "")
    return checker.problems


def as_raw(value):
    """An in-memory scenario as the untyped data a file would give, so that
    :func:`check_raw` judges both alike: dataclasses become mappings
    (obstacles with their ``_tag``), tuples lists; anything else is kept
    as it is, to be judged."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        raw = {f.name: as_raw(getattr(value, f.name))
               for f in dataclasses.fields(value)}
        if type(value) in OBSTACLE_TYPES.values():
            raw["_tag"] = f"!{type(value).__name__}"
        return raw
    if isinstance(value, (list, tuple)):
        return [as_raw(item) for item in value]
    return value


# --- Pass 2: the values of a typed Scenario ------------------------------

# The parameter-range rules live with the parameters (params.py), so that a
# system constructor and a scenario file apply the same rule and message.
_POSITIVE = POSITIVE
_SIZE = Range(low=0.0, high=MAX_COORDINATE)
"""A radius or a box side: positive, and no larger than a coordinate."""


def _finite(x) -> bool:
    if not isinstance(x, (int, float)) or isinstance(x, bool):
        return False
    try:
        return math.isfinite(x)
    except OverflowError:  # An int beyond float range.
        return False


class _ValueChecker:
    def __init__(self, source):
        self.source = source
        self.problems: list[Problem] = []

    def add(self, field, message):
        self.problems.append(Problem(self.source, field, message))

    def numbers(self, field, values, n=None, what="",
                bound: float = None) -> bool:
        """Checks a list of ``n`` finite numbers, each within ±``bound``;
        True when it is one."""
        if not isinstance(values, (list, tuple)):
            self.add(field, f"expected a list, got {describe(values)}")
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
            elif bound is not None and abs(x) > bound:
                self.add(f"{field}[{k}]", f"{x:g} is beyond ±{bound:g} m, "
                         "the bound on coordinates")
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


def _check_obstacles(scenario, c: _ValueChecker) -> list:
    """Checks each obstacle; returns the ones fit for distance queries."""
    good = []
    for k, obstacle in enumerate(scenario.obstacles):
        where = f"obstacles[{k}]"
        if isinstance(obstacle, Circle):
            ok = c.numbers(f"{where}.center", obstacle.center, 2, "[u, v]",
                           MAX_COORDINATE)
            ok &= c.number(f"{where}.radius", obstacle.radius, _SIZE)
        elif isinstance(obstacle, Box):
            ok = c.numbers(f"{where}.center", obstacle.center, 2, "[u, v]",
                           MAX_COORDINATE)
            ok &= c.numbers(f"{where}.size", obstacle.size, 2,
                            "[length, width]")
            if ok:
                for j, x in enumerate(obstacle.size):
                    ok &= c.number(f"{where}.size[{j}]", x, _SIZE)
            ok &= c.number(f"{where}.angle", obstacle.angle)
        elif isinstance(obstacle, Polygon):
            ok = isinstance(obstacle.vertices, (list, tuple))
            if not ok:
                c.add(f"{where}.vertices", "expected a list of [u, v]")
            for j, vertex in enumerate(obstacle.vertices if ok else []):
                ok &= c.numbers(f"{where}.vertices[{j}]", vertex, 2,
                                "[u, v]", MAX_COORDINATE)
            if ok:
                message = polygon_problem(obstacle.vertices)
                if message:
                    c.add(f"{where}.vertices", message)
                    ok = False
        else:
            c.add(where, f"expected {OBSTACLE_TAGS_TEXT}, got "
                  f"{type(obstacle).__name__}")
            ok = False
        if ok:
            good.append((where, obstacle))
    return good


def _check_parameters(scenario, c: _ValueChecker) -> None:
    """The parameter groups' ranges, the sonar angles, the limits between
    parameters and the one loop rate: :func:`params.parameter_problems`."""
    for field, message in parameter_problems(
            robot=scenario.robot, sonar=scenario.sonar,
            planner=scenario.planner, controller=scenario.controller,
            noise=getattr(scenario, "noise", None)):
        c.add(field, message)


def _may_come_within(obstacle, points, radius) -> bool:
    """Whether ``obstacle`` may lie within ``radius`` of one of ``points``
    (True for a polygon: not worth bounding)."""
    if isinstance(obstacle, Circle):
        reach = obstacle.radius
    elif isinstance(obstacle, Box):
        reach = 0.5 * math.hypot(*obstacle.size)
    else:
        return True
    u, v = obstacle.center[:2]
    return any(math.hypot(p[0] - u, p[1] - v) <= reach + radius + 1e-9
               for p in points)


def _check_free(scenario, obstacles, c: _ValueChecker, goal_ok, starts_ok):
    """Starts and goal must leave the robot's body clear of every obstacle."""
    if not obstacles:
        return
    radius = scenario.robot.body_radius
    points = []
    if goal_ok:
        points.append(("goal", scenario.goal[:2], "the object"))
    for k in starts_ok:
        points.append((f"starts[{k}]", scenario.starts[k][:2], "the start"))
    # Only obstacles whose bounding disc comes within a radius of a point
    # can decide either message: building the field (and its tree) of all
    # 10,000 obstacles of a large world for three points was a fifth of
    # the file's load time.
    field = ObstacleField([
        obstacle for _, obstacle in obstacles
        if _may_come_within(obstacle, [p for _, p, _ in points], radius)])
    for where, point, what in points:
        d = field.signed_distance(point)
        if d <= 0.0:
            c.add(where, f"{what} ({point[0]:g}, {point[1]:g}) is inside an "
                  "obstacle (or on its boundary)")
        elif d < radius:
            c.add(where, f"{what} ({point[0]:g}, {point[1]:g}) is "
                  f"{d:.3f} m from an obstacle, within one robot radius "
                  f"(robot.body_radius = {radius:g})")


def _parameter_groups() -> dict:
    """A scenario's parameter groups and their dataclasses."""
    from drake_adaptive.systems.noise import NoiseParams
    return {"robot": RobotParams, "sonar": SonarParams,
            "planner": PlannerParams, "controller": ControllerParams,
            "noise": NoiseParams}


def check_scenario(scenario, source: str = "<python>", *,
                   schema_checked: bool = False) -> list[Problem]:
    """Every problem with ``scenario`` (a
    :class:`~drake_adaptive.worlds.scenario.Scenario`, from a file or built
    in code): first its schema (:func:`check_raw` on :func:`as_raw`), then,
    if the types are right, its values (see the module).

    ``schema_checked``: the scenario was just built from untyped data that
    :func:`check_raw` accepted (``load_scenario`` does so), so the schema
    pass is skipped; walking 10,000 obstacles through :func:`as_raw` again
    was a third of the validation's time."""
    if not dataclasses.is_dataclass(scenario) or isinstance(scenario, type):
        return [Problem(source, "", f"expected a Scenario, got "
                        f"{type(scenario).__name__}")]
    if not schema_checked:
        problems = check_raw(as_raw(scenario), type(scenario), source)
        if problems:
            return problems
    # A group of another type (a dict where a RobotParams goes) passes
    # the schema walk, which sees a mapping either way; every rule below
    # reads the group's fields.
    wrong = [Problem(source, name, f"expected a {kind.__name__}, got "
                     f"{type(getattr(scenario, name, None)).__name__}")
             for name, kind in _parameter_groups().items()
             if not isinstance(getattr(scenario, name, kind()), kind)]
    if wrong:
        return wrong
    c = _ValueChecker(source)
    c.number("t_max", scenario.t_max, _POSITIVE)
    ticks = tick_problem(scenario.t_max, scenario.planner.dt)
    if ticks:
        c.add("t_max", ticks)
    from drake_adaptive.planners import planner_names, ring_problems
    if scenario.planner_kind not in planner_names():
        c.add("planner_kind", f"unknown planner {scenario.planner_kind!r}; "
              f"known: {', '.join(planner_names())}")
    else:
        for field, message in ring_problems(scenario.planner_kind,
                                            scenario.sonar):
            c.add(field, message)
    goal_ok = c.numbers("goal", scenario.goal, 2, "[u, v]", MAX_COORDINATE)
    starts_ok = []
    if not scenario.starts:
        c.add("starts", "at least one start [u, v, theta] is needed")
    else:
        for k, start in enumerate(scenario.starts):
            if c.numbers(f"starts[{k}]", start, 3, "[u, v, theta]") and (
                    c.numbers(f"starts[{k}]", start[:2],
                              bound=MAX_COORDINATE)):
                starts_ok.append(k)
    if scenario.workspace:
        if c.numbers("workspace", scenario.workspace, 4,
                     "[u_min, v_min, u_max, v_max]", MAX_COORDINATE):
            u0, v0, u1, v1 = scenario.workspace
            if not (u0 < u1 and v0 < v1):
                c.add("workspace", "expected u_min < u_max and v_min < "
                      "v_max")
    obstacles = _check_obstacles(scenario, c)
    _check_parameters(scenario, c)
    if _finite(scenario.robot.body_radius):
        _check_free(scenario, obstacles, c, goal_ok, starts_ok)
    return c.problems


def tick_problem(t_max, dt) -> str:
    """Why ``t_max / dt`` planner ticks are too many (:data:`MAX_TICKS`),
    or ``""``; values that are not positive numbers are other checks'."""
    try:
        t_max, dt = float(t_max), float(dt)
    except (TypeError, ValueError, OverflowError):
        return ""
    if not (t_max > 0.0 and dt > 0.0 and math.isfinite(t_max)):
        return ""
    ticks = t_max / dt
    if ticks > MAX_TICKS:
        return (f"{t_max:g} s at planner.dt = {dt:g} s is {ticks:.3g} "
                f"ticks, more than the {MAX_TICKS:,} a run may have")
    return ""


def scenario_warnings(scenario, source: str = "<python>") -> list[Problem]:
    """What is allowed but likely a mistake: a start heading beyond ±2π
    (:data:`HEADING_WARNING`), most likely degrees given for radians.
    Assumes :func:`check_scenario` found nothing."""
    warnings = []
    for k, start in enumerate(scenario.starts):
        theta = start[2]
        if abs(theta) > HEADING_WARNING:
            warnings.append(Problem(
                source, f"starts[{k}][2]", f"heading {theta:g} rad is "
                "beyond ±2π: headings are in radians (if degrees were "
                f"meant, {math.radians(theta):.4g} rad)"))
    return warnings


_warned: set[str] = set()


def validate_scenario(scenario, source: str = "<python>", *,
                      schema_checked: bool = False) -> None:
    """Raises :class:`ScenarioValidationError` listing every problem of
    ``scenario`` (a file's, or one built or changed in Python: the same
    rules and messages); ``source`` names it in the messages. Logs each
    warning of :func:`scenario_warnings` once per process (logger
    ``drake_adaptive.worlds``). ``schema_checked``: see
    :func:`check_scenario`."""
    problems = check_scenario(scenario, source,
                              schema_checked=schema_checked)
    if problems:
        raise ScenarioValidationError(problems)
    for warning in scenario_warnings(scenario, source):
        if str(warning) not in _warned:
            _warned.add(str(warning))
            _log.warning("%s", warning)
