"""Typed parameter sets, with the paper's values (eqs. 13-14) as defaults.

Values the paper leaves open carry defaults chosen here; each says why.
All lengths are metres, speeds m/s, angles as noted, times seconds.
"""

import copy
import dataclasses
import math
import typing


# --- Parameter-range rules -------------------------------------------------
#
# The one home of every range rule on a parameter: the system constructors
# (through ``validate``) and ``worlds.validation`` (through
# :func:`parameter_problems`) both apply them, so a Python constructor and a
# scenario file get the same rule and the same message.

@dataclasses.dataclass(frozen=True)
class Range:
    """Allowed values of one parameter: ``low < x`` (or ``<=`` with
    ``closed_low``) and likewise for ``high``; None is unbounded."""

    low: float = None
    high: float = None
    closed_low: bool = False
    closed_high: bool = True

    def violation(self, x) -> typing.Optional[str]:
        if self.low is not None and (x < self.low or (
                x == self.low and not self.closed_low)):
            return f"must be {'>=' if self.closed_low else '>'} {self.low:g}"
        if self.high is not None and (x > self.high or (
                x == self.high and not self.closed_high)):
            return f"must be {'<=' if self.closed_high else '<'} " + (
                f"{self.high:g}")
        return None


POSITIVE = Range(low=0.0)
NON_NEGATIVE = Range(low=0.0, closed_low=True)

JUDGE_GOAL_TOLERANCE = 0.05
"""The judge's default goal tolerance (m). Its value is the paper
planner's default ``goal_tolerance`` (about a dozen motion steps d_n), but
it is the judge's own number: ``--set planner.goal_tolerance=10`` changes
when a planner stops, not what ``reached`` means. Here, below every
folder, so that reachability (``worlds``) decides with the judge's
number without importing the judge."""

SONAR_COUNT = 8
"""The paper planner's rules (eq. 7, the turn areas of Fig. 4b) are written
for the paper's eight sonars (``planners/paper.py`` refuses another ring);
the other planners read a ring of any length."""

MAX_SENSORS = 4096
"""Sensors per ring: a bound on the cost of a tick (the 720-beam laser's
cost is in docs/notes/2026-12-25-any-ring.md), so that any accepted
scenario simulates in bounded time."""

Problems = list[tuple[str, str]]
"""(field, what is wrong), the field dotted from its group, e.g.
``("planner.d_s", "must be > 0, got -1")``."""


def _finite(x) -> bool:
    return (isinstance(x, (int, float)) and not isinstance(x, bool)
            and math.isfinite(x))


def _describe(value) -> str:
    """A short account of ``value`` for an error message."""
    if value is None:
        return "None"
    text = repr(value)
    if len(text) > 60:
        text = text[:57] + "..."
    if isinstance(value, bool):
        return f"a boolean ({value})"
    if isinstance(value, str):
        return f"text {text}"
    return f"{type(value).__name__} {text}"


def number_problem(x, allowed: Range = None) -> typing.Optional[str]:
    """Why ``x`` is not a finite number within ``allowed``, or None."""
    if not _finite(x):
        return f"must be a finite number, got {x!r}"
    message = allowed.violation(x) if allowed else None
    return f"{message}, got {x:g}" if message else None


def numbers_problems(field: str, values) -> Problems:
    """Problems of a list of finite numbers."""
    if not isinstance(values, (list, tuple)):
        return [(field, f"expected a list, got {_describe(values)}")]
    return [(f"{field}[{k}]", f"must be a finite number, got {x!r}")
            for k, x in enumerate(values) if not _finite(x)]


def field_problems(params, ranges: dict, prefix: str) -> Problems:
    """The range problems of each field of dataclass ``params``: a list
    field must hold finite numbers, a number field be finite and in its
    range (``ranges[name]``, unbounded when absent), a switch (a ``bool``
    field) be True or False. A value of the wrong kind (text, a list for
    a number, a number for a list or a switch) is reported too: a
    parameter group built in code meets no schema check."""
    problems = []
    for f in dataclasses.fields(params):
        value = getattr(params, f.name)
        where = f"{prefix}.{f.name}" if prefix else f.name
        if f.type in (bool, "bool"):
            # A switch given 1, "yes" or a list would read as truthy and
            # turn a rule on without a word.
            import numpy
            if not isinstance(value, (bool, numpy.bool_)):
                problems.append((where, f"expected True or False, got "
                                 f"{_describe(value)}"))
        elif typing.get_origin(f.type) is list and not isinstance(
                value, (list, tuple)):
            problems.append((where, f"expected a list of numbers, got "
                             f"{_describe(value)}"))
        elif isinstance(value, (list, tuple)):
            if f.type in (float, int, "float", "int"):
                problems.append((where, f"expected a number, got "
                                 f"{_describe(value)}"))
            else:
                problems += numbers_problems(where, value)
        elif isinstance(value, (int, float)) and not isinstance(value, bool):
            message = number_problem(value, ranges.get(f.name))
            if message:
                problems.append((where, message))
            elif f.type is int and value != int(value):
                problems.append((where, f"must be a whole number, got "
                                 f"{value:g}"))
        elif f.type in (float, int, "float", "int"):
            problems.append((where, f"expected a number, got "
                             f"{_describe(value)}"))
    return problems


def raise_problems(problems: Problems, what: str = "") -> None:
    """Raises ``ValueError`` listing ``problems``, one ``field: message``
    line each; nothing when there are none."""
    if problems:
        lines = [f"{field}: {message}" for field, message in problems]
        head = f"{what}: " if what else ""
        raise ValueError(head + "\n".join(lines) if len(lines) == 1 else (
            head + "invalid parameters\n" + "\n".join(lines)))



# --- Argument checks of the Python entry points ------------------------------
#
# A wrong type is a TypeError, a right type with a wrong value a ValueError;
# each message names the function, the argument and what it must be, as
# ``owner: argument must be <what>, got <what it was>``.

def argument_error(owner: str, argument: str, expected: str, value,
                   kind=TypeError) -> Exception:
    """The error naming ``argument`` of ``owner`` and what it must be."""
    head = f"{owner}: " if owner else ""
    return kind(f"{head}{argument} must be {expected}, got "
                f"{_describe(value)}")


def error_line(error: BaseException) -> str:
    """The first line of ``error``'s message (Drake's run on with a
    troubleshooting link), or its type's name when it has none: what a
    one-line message quotes of an error it rewords."""
    text = str(error)
    return text.splitlines()[0] if text else type(error).__name__


def is_real(x) -> bool:
    """A real number (a NumPy one too), not a boolean."""
    import numbers
    return isinstance(x, numbers.Real) and not isinstance(x, bool)


def finite_real(x) -> bool:
    """A real number that is neither NaN nor infinite (an integer of any
    size included: it is compared, never converted)."""
    return is_real(x) and x == x and x not in (math.inf, -math.inf)


def is_sequence(value) -> bool:
    """A list, tuple, array or the like: sized and iterable, not text and
    not a mapping."""
    return (not isinstance(value, (str, bytes, dict))
            and hasattr(value, "__len__") and hasattr(value, "__iter__"))


def check_vector(owner: str, argument: str, value, size: int,
                 expected: str) -> list[float]:
    """``value`` as ``size`` finite floats: a sequence of real numbers
    (``TypeError`` otherwise: text, a number, a mapping), of that length
    and finite (``ValueError``). ``expected`` says what it stands for,
    e.g. ``"[u, v, θ] (3 finite numbers)"``."""
    if not is_sequence(value) or not all(is_real(x) for x in value):
        raise argument_error(owner, argument, expected, value)
    items = list(value)
    try:
        if len(items) == size and all(map(finite_real, items)):
            return [float(x) for x in items]
    except OverflowError:
        pass
    raise argument_error(owner, argument, expected, value, ValueError)


def check_instance(owner: str, argument: str, value, kinds,
                   expected: str, *, optional: bool = True):
    """``value`` itself when it is one of ``kinds`` (or None, when
    ``optional``); else ``TypeError`` naming the argument."""
    kinds = kinds if isinstance(kinds, tuple) else (kinds,)
    if value is None and optional:
        return value
    if isinstance(value, kinds) and not (isinstance(value, bool)
                                         and bool not in kinds):
        return value
    raise argument_error(owner, argument, expected
                         + (" (or None)" if optional else ""), value)


def check_number(owner: str, argument: str, value,
                 allowed: Range = None, unit: str = "") -> float:
    """``value`` as a float: a real number (``TypeError`` otherwise:
    text, a boolean, a list), finite and within ``allowed``
    (``ValueError``). ``unit`` names what it counts, e.g. ``"of metres"``."""
    what = f"a number {unit}".rstrip()
    if not is_real(value):
        raise argument_error(owner, argument, what, value)
    problem = number_problem(value, allowed)
    if problem:
        head = f"{owner}: " if owner else ""
        raise ValueError(f"{head}{argument} {problem}")
    return float(value)


def check_name(owner: str, argument: str, value) -> str:
    """``value`` when it is a non-empty str (a name Drake keeps)."""
    if not isinstance(value, str):
        raise argument_error(owner, argument, "a non-empty str", value)
    if not value:
        raise argument_error(owner, argument, "a non-empty str", value,
                             ValueError)
    return value


def check_bool(owner: str, argument: str, value) -> bool:
    """``value`` when it is True or False (a NumPy bool too)."""
    import numpy
    if isinstance(value, (bool, numpy.bool_)):
        return bool(value)
    raise argument_error(owner, argument, "True or False", value)


def checked_params(owner: str, argument: str, value, kind):
    """A private copy (:func:`frozen_copy`) of the parameter group
    ``value``, or ``kind()`` for None; ``TypeError`` naming the argument
    when it is not a ``kind``."""
    check_instance(owner, argument, value, kind, f"a {kind.__name__}")
    return frozen_copy(value if value is not None else kind())


class _Checked:
    """``problems``/``validate`` for a parameter dataclass whose ranges are
    the class attribute ``RANGES`` and whose own multi-field rules are
    :meth:`_rule_problems`."""

    RANGES: typing.ClassVar[dict] = {}
    GROUP: typing.ClassVar[str] = ""

    def problems(self, prefix: str = None) -> Problems:
        """Every problem with these values, fields named ``prefix.field``
        (default: the scenario group, e.g. ``planner``)."""
        prefix = self.GROUP if prefix is None else prefix
        return (field_problems(self, self.RANGES, prefix)
                + self._rule_problems(prefix))

    def validate(self, prefix: str = None) -> None:
        """Raises ``ValueError`` naming each field out of range."""
        raise_problems(self.problems(prefix))

    def _rule_problems(self, prefix: str) -> Problems:
        return []


def _dotted(prefix: str, name: str) -> str:
    return f"{prefix}.{name}" if prefix else name


def frozen_copy(params):
    """A private copy of a parameter dataclass, for a system to keep: later
    changes to the caller's instance (or to what a property hands out) never
    reach a built system."""
    return copy.deepcopy(params)


def copied_property(field: str, doc: str) -> property:
    """A read-only property handing out a :func:`frozen_copy` of
    ``self.<field>``: the parameters a system was built with, which a
    change to the copy never reaches. ``doc`` names the type."""
    return property(lambda self: frozen_copy(getattr(self, field)), doc=doc)


def _paper_sonar_angles() -> list[float]:
    return [-90.0, -50.0, -30.0, -10.0, 10.0, 30.0, 50.0, 90.0]


@dataclasses.dataclass
class RobotParams(_Checked):
    """The differential-drive robot of eq. (2) and eq. (13)."""

    GROUP: typing.ClassVar[str] = "robot"
    RANGES: typing.ClassVar[dict] = {
        "wheel_radius": POSITIVE, "half_axle": POSITIVE,
        "v_max": POSITIVE, "body_radius": POSITIVE,
        "a_max": NON_NEGATIVE, "path_error": NON_NEGATIVE}

    wheel_radius: float = 0.0925
    """r of eq. (13). The kinematics of eq. (2) work in wheel *linear*
    speeds, so r only matters to a caller converting to wheel rad/s."""

    half_axle: float = 0.167
    """b of eq. (13): half the distance between the two driving wheels."""

    v_max: float = 0.4
    """Bound on each wheel's linear speed, eq. (13)."""

    a_max: float = 0.0
    """Bound on each wheel's linear acceleration (m/s²); 0: none (the
    paper's robot, whose wheels take any commanded speed at once). With a
    bound the plant changes each applied wheel speed by at most
    a_max · Δt per period, as a motor with a torque limit would. Off by
    default so that the paper's runs stay as they are; an ``extended``
    robot left at 0 gets ``EXTENDED_A_MAX`` (loop/robots.py). The bound
    is the kinematic plant's: a MultibodyPlant robot's wheels follow their
    PD drive (``WheelDriveParams``), and there the planner's own ramp
    (``extended`` never asks for more than a_max) is the only limit."""

    path_error: float = 0.0
    """How far (m) the robot's position may run from where its wheel
    commands take it within a stopping horizon of ``extended`` (a period
    of latency and the braking, some 0.5 s): wheel slip and spin-up on a
    physical robot. ``extended`` widens the body its stopping rule sweeps
    by as much of it as the map's path ahead leaves room for beyond the
    body (``planners/extended.py``, ``path_margin``). 0: the robot drives
    its commands exactly, as the kinematic plant does; an ``extended``
    MultibodyPlant robot left at 0 gets ``MULTIBODY_PATH_ERROR``
    (loop/robots.py). The other planners do not read it."""

    body_radius: float = 0.2
    """Radius of the disk that stands for the robot body in collision checks
    and on which the sonars sit. Not in the paper: eq. (13)'s b = 0.167 m and
    the eight-sonar front ring match a Pioneer-class robot (about 0.4 m
    across), and the disk must contain both wheels (> b)."""

    def _rule_problems(self, prefix):
        return body_radius_problems(self, prefix)


@dataclasses.dataclass
class SonarParams(_Checked):
    """The range-sensor ring: by default the paper's eight sonars of
    eq. (13) (``paper8``); :meth:`with_ring` gives the other named rings
    (:data:`SONAR_RINGS`). Any number of sensors may be given: the
    ``ranges`` ports are as wide as ``angles_deg`` is long."""

    GROUP: typing.ClassVar[str] = "sonar"
    SETTINGS: typing.ClassVar[dict] = {"ring": "with_ring"}
    """Names an override may set besides the fields (worlds/overrides.py):
    ``ring`` calls :meth:`with_ring`."""
    RANGES: typing.ClassVar[dict] = {
        "max_range": POSITIVE, "mount_radius": NON_NEGATIVE,
        "beam_width_deg": Range(low=0.0, high=180.0, closed_low=True,
                                closed_high=False),
        "rays_per_beam": Range(low=1, closed_low=True, high=64),
        "period": POSITIVE}

    angles_deg: list[float] = dataclasses.field(
        default_factory=_paper_sonar_angles)
    """θ_s1..θ_sn, by default the eight of eq. (13), in the paper's order
    and sign: positive *clockwise* from the heading, so s1..s4 look left.
    In the CCW-positive world frame the beam of sensor i points at
    θ - θ_si. Any length of at least one."""

    max_range: float = 0.65
    """d_e, the largest distance a sonar reports (not in the paper). It must
    be well above d_s, or the small heading oscillations of boundary
    following lose the echo and the robot falls into self-rotation at every
    step; and short against the gaps between obstacles, or echoes from
    obstacles that are not in the way keep the robot in avoidance. 0.65 m
    (d_s + 0.4 m) does both in the paper's worlds."""

    mount_radius: float = 0.2
    """Distance from the robot's point P to each sonar; the sonars sit on the
    body edge and look radially outward, so a range is a clearance between
    the body and the obstacle along the beam."""

    beam_width_deg: float = 30.0
    """Full width (°) of each beam's cone; the sonar reports the nearest
    echo in it, cast as ``rays_per_beam`` rays spread evenly over the cone.
    A real ultrasonic sonar's beam is some 25-30° wide. The cone matters: with
    one ray per sonar the 40° gaps between s1/s2 and s7/s8 lose a convex
    corner as soon as the robot passes it, and the robot wraps every corner
    in a stutter of avoidance and self-rotation. 0 models one ray."""

    rays_per_beam: int = 3
    """Rays cast per sonar (edges and centre of the cone)."""

    period: float = 0.1
    """Sampling period of the ring (s); the paper's Δt. It must equal
    ``PlannerParams.dt`` and ``ControllerParams.period`` in one loop (see
    :func:`rate_problems`)."""

    def _rule_problems(self, prefix):
        return angle_range_problems(self, prefix)

    def with_ring(self, name: str) -> "SonarParams":
        """A copy of these parameters with the named ring's sensors
        (:data:`SONAR_RINGS`: angles, beam width, rays per beam); range,
        mount and period kept. ``ValueError`` (one line) for an unknown
        name."""
        return dataclasses.replace(self, **ring_fields(name))


# --- Named rings -------------------------------------------------------------
#
# ``--set sonar.ring=NAME`` and a scenario file's ``sonar: {ring: NAME}``
# set the fields below (worlds/overrides.py, worlds/scenario.py); the
# ring's name is not kept, only its fields.

def _pioneer16_angles() -> list[float]:
    # The Pioneer 3-DX's two sonar arrays (MobileRobots, "Pioneer 3
    # Operations Manual", 2006, the sonar figure of the body chapter):
    # front array 90, 50, 30, 10, -10, -30, -50, -90 degrees and rear array
    # -90, -130, -150, -170, 170, 150, 130, 90 (CCW-positive, numbered
    # clockwise from the front left). In this project's clockwise-positive
    # convention, numbered as the robot numbers them: the front eight are
    # the paper's, then the rear eight from the right side round to the
    # left. The disk body puts each sensor on the rim along its beam, so
    # the two 90° sensors of each side sit at one point (on the robot the
    # front one is near the nose, the rear one near the tail) and read
    # alike.
    return _paper_sonar_angles() + [
        90.0, 130.0, 150.0, 170.0, -170.0, -150.0, -130.0, -90.0]


LASER_FIELD_DEG = 270.0
LASER_BEAMS = 720
"""``laser270``: a scanning range finder's 270° field in 720 beams (the
BARN challenge's laser), each beam one ray."""


def _laser_angles() -> list[float]:
    # Beam k looks at the centre of the k-th of 720 equal slices of the
    # field, so that the beams (each as wide as a slice) tile it.
    step = LASER_FIELD_DEG / LASER_BEAMS
    return [-LASER_FIELD_DEG / 2.0 + (k + 0.5) * step
            for k in range(LASER_BEAMS)]


SONAR_RINGS = {
    "paper8": lambda: dict(angles_deg=_paper_sonar_angles(),
                           beam_width_deg=30.0, rays_per_beam=3),
    "ring16": lambda: dict(angles_deg=_pioneer16_angles(),
                           beam_width_deg=30.0, rays_per_beam=3),
    "laser270": lambda: dict(angles_deg=_laser_angles(),
                             beam_width_deg=LASER_FIELD_DEG / LASER_BEAMS,
                             rays_per_beam=1),
}
"""The named rings: name -> a function giving their fields.

- ``paper8`` (the default): the paper's eight sonars, exactly
  ``SonarParams()``'s fields.
- ``ring16``: a Pioneer-class robot's front and rear arrays (see
  ``_pioneer16_angles``), the same 30° sonar as the paper's.
- ``laser270``: 720 beams over 270°, each one ray, as wide as the
  spacing (0.375°): a direction in the field lies in exactly one beam's
  cone, so the rules that ask which cone holds a direction
  (``planners/_follow.beam_covering``) see no gaps. ``max_range`` is not
  set: a laser reads farther than a sonar (``--set sonar.max_range=4``).
"""


def ring_names() -> list[str]:
    """The named rings, the default first."""
    return list(SONAR_RINGS)


def ring_fields(name) -> dict:
    """The fields of the ring called ``name``; ``ValueError`` (one line)
    for another name."""
    if not isinstance(name, str) or name not in SONAR_RINGS:
        raise ValueError(f"unknown sonar ring {name!r}; known: "
                         f"{', '.join(SONAR_RINGS)}")
    return SONAR_RINGS[name]()


@dataclasses.dataclass
class PlannerParams(_Checked):
    """The adaptive path planner of section III, eq. (14)."""

    GROUP: typing.ClassVar[str] = "planner"
    RANGES: typing.ClassVar[dict] = {
        "d_n": POSITIVE, "l": POSITIVE, "dt": POSITIVE, "v_c": POSITIVE,
        "d_s": POSITIVE, "goal_tolerance": POSITIVE,
        "situation_tolerance": NON_NEGATIVE,
        "leave_margin": NON_NEGATIVE,
        "max_turn_deg": Range(low=0.0, high=180.0, closed_high=False),
        "goal_change_tolerance": NON_NEGATIVE,
        "d_s_min": POSITIVE, "reverse_after": NON_NEGATIVE,
        "keep_right": NON_NEGATIVE, "forget_after": NON_NEGATIVE,
        "hit_radius": POSITIVE, "hit_departed": POSITIVE,
        "tangent_leave_margin": NON_NEGATIVE, "look_spacing": POSITIVE,
        "beside_deg": Range(low=0.0, high=90.0, closed_low=True),
        "goal_side_tie_deg": NON_NEGATIVE,
        "replan_period": POSITIVE, "map_margin": NON_NEGATIVE,
        "min_follow": NON_NEGATIVE,
        "side_deadband_deg": Range(low=0.0, high=90.0, closed_low=True,
                                   closed_high=False)}

    d_n: float = 0.004
    """Motion step of eqs. (5) and (10)."""

    l: float = 0.1
    """Radius of obstacle avoidance in eq. (8)."""

    dt: float = 0.1
    """Δt, the planner's update period."""

    v_c: float = 0.04
    """Constant wheel speed of self-rotation, eqs. (11)-(12). Not read
    for ``extended`` with ``speed_rule``: its controller turns at
    ``planners.extended.rotation_speed`` of the robot
    (``loop/robots.py``, ``controller_planner``)."""

    d_s: float = 0.25
    """Safety distance of eq. (8), measured from the body edge (not in the
    paper). At d_si = d_s eq. (8) gives 90°: the robot moves along the
    obstacle. 0.25 m keeps the 0.4 m body clear of walls with room for the
    overshoot of turning at 0.4 m/s wheel speed."""

    goal_tolerance: float = 0.05
    """The object counts as reached when d_ro (eq. 3) is at most this (not in
    the paper): about a dozen motion steps d_n."""

    situation_tolerance: float = 0.001
    """Situation 1 of section III holds when d_ro is at most the running
    minimum of all past d_ro plus this (not in the paper). A quarter of d_n:
    a distance as small as the best so far, to well under one step, still
    counts as "minimal after comparing the distances in the past"."""

    leave_margin: float = 0.1
    """To leave obstacle avoidance for motion tracking, d_ro must also be at
    least this much (m) below its value where the present avoidance began
    (not in the paper; 0.1 m = l of eq. 8). Without it a robot whose way to
    the object grazes an obstacle switches between the two modes at every
    step; with it, it first follows the obstacle until it has gained l.
    The baselines' leave rules gain the same margin: Bug2's leave point
    this much nearer than its hit point, TangentBug's d_reach this much
    below d_followed."""

    max_turn_deg: float = 170.0
    """Bound on the turn |θ_f - θ| that eq. (9) may ask for in one step. A
    request past 180° would wrap and turn the robot the other way, towards
    the obstacle; bounding it keeps the turn on the side eq. (7) chose."""

    goal_change_tolerance: float = 0.01
    """A ``goal`` input that moves farther than this (m) from the goal the
    planner's memory was built for is a new goal: the planner starts afresh
    (running minimum of d_ro, d_hit, t_r, self-rotation, the goal-reached
    latch; not in the paper, whose object never moves). 1 cm, a couple of
    motion steps d_n: smaller moves are read as jitter of the goal's source
    and keep the memory, while each step still heads for the goal as it now
    is. 0 restarts on any change."""

    # The switches of the ``extended`` planner (planners/extended.py); the
    # paper's planner reads none of them. Each turns one addition on or
    # off, so that its effect can be measured alone.
    hit_memory: bool = True
    """extended: remember hit points; meeting one again flips t_r."""

    tangent_leave: bool = True
    """extended: leave the boundary when the sonars show a free way to the
    object that brings d_ro below its best on this boundary (TangentBug)."""

    reverse_after: float = 1.5
    """extended: when d_ro has grown this much (m) above its value where
    the present avoidance began, the robot turns back and follows the
    obstacle the other way, once per avoidance; 0 turns it off."""

    goal_side: bool = False
    """extended: at a hit point, go round by the side whose free sonar
    beam points nearest the object (eq. 7 on a tie or with none free)."""

    adaptive_d_s: bool = True
    """extended: the safety distance shrinks to the gap the robot is in,
    down to ``d_s_min``."""

    d_s_min: float = 0.05
    """extended: the least safety distance (m) the adaptation may use: the
    margin by which the body stays clear of the obstacles beside it."""

    echo_map: bool = True
    """extended: remember where echoes were seen (a grid of 5 cm cells),
    search a path to the object on it (unknown = free, cells within the
    body radius of an echo blocked) and steer by a carrot on
    that path: the side to go round, when to leave, where to track
    (planners/_echo_map.py). With no path on the map, as if off."""

    keep_right: float = 0.0
    """extended, with ``echo_map``: cells left of the line from the robot
    to the object cost this fraction more on the map, so that of two
    nearly equal ways round what is ahead the path keeps it on the left
    (two robots meeting head-on both turn right, as ships do). 0: off.
    Off by default: beside ``forget_after`` it added nothing on the
    crossings and cost BARN worlds (measured: docs/planners.md,
    ``forget_after``)."""

    forget_after: float = 60.0
    """extended, with ``echo_map``: a map cell not seen for this long (s)
    is forgotten, so that the trail of something that moved (another
    robot) does not stay a wall. 0: never. The measurements behind 60 s
    are in docs/planners.md (``forget_after``)."""

    squeeze_guard: bool = False
    """extended, with ``adaptive_d_s``: where an echo beside the robot is
    already nearer than ``d_s_min`` the adaptation gives the paper's d_s
    back, so the robot steers off instead of squeezing on."""

    speed_rule: bool = True
    """extended: drive at the robot's ``v_max`` where the way is clear and
    slower where the sonars show less room than it needs to stop
    (``planners/extended.py``, :func:`stopping_speed`); the paper's d_n is
    not read. Off: every step is d_n, as the paper's. With it on, a robot
    whose ``a_max`` is 0 gets ``EXTENDED_A_MAX`` (the planner brakes with
    it, so the wheels must have it)."""

    # extended's tuned constants. Lengths of the body are in body radii
    # (``robot.body_radius``, R): each was tuned at R = 0.2 m as the
    # length in metres noted, and the multiple carries it to another body.
    # Times are seconds, turned into steps of ``dt``.
    hit_radius: float = 1.5
    """extended, ``hit_memory``: within this many R (0.3 m at R = 0.2) of
    a remembered hit point the robot is back at it."""

    hit_departed: float = 5.0
    """extended, ``hit_memory``: a hit point is remembered once the robot
    has followed the obstacle this many R (1 m) from it: a short avoidance
    that ends near where it began is not a tour of the obstacle, and
    flipping t_r on it made the robot dither."""

    tangent_leave_margin: float = 0.5
    """extended, ``tangent_leave``: the TangentBug leave needs d_reach this
    many R (0.1 m, = l of eq. 8) below d_followed."""

    look_spacing: float = 2.5
    """extended: distance in R (0.5 m) the robot follows between two turns
    in place to look towards the object (or the carrot)."""

    beside_deg: float = 25.0
    """extended, ``adaptive_d_s``: sonars at least this far (°) off the
    heading (s1-s3, s6-s8) measure the gap beside the robot; the front
    pair s4, s5 looks at what is ahead."""

    goal_side_tie_deg: float = 45.0
    """extended, ``goal_side``: free beams on the two sides whose offsets
    from the object's direction differ by less than this (°) are a tie:
    eq. (7) decides (measurements: docs/planners.md)."""

    replan_period: float = 1.0
    """extended, ``echo_map``: time (s) between two path searches on the
    map when no new echo lies on the path."""

    map_margin: float = 0.0
    """extended, ``echo_map``: map cells whose centre lies within
    (1 + this) R of an echo cell are blocked (measurements:
    docs/planners.md, ``MAP_MARGIN``)."""

    min_follow: float = 1.0
    """extended, ``echo_map``: an avoidance lasts at least this long (s)
    before the robot may leave it for the carrot. Without it a robot whose
    carrot lay just past the end of the obstacle beside it turned in
    place, right by eq. (9) and left towards the carrot, one step each,
    for ever (4 of 200 random worlds stuck, e.g. seed 124)."""

    side_deadband_deg: float = 15.0
    """extended, ``echo_map``: a carrot within this (°) of the obstacle's
    direction, or of the opposite direction, names no side: t_r stays as
    it is."""


@dataclasses.dataclass
class ControllerParams(_Checked):
    """The PI position controller that tracks the planner's reference."""

    GROUP: typing.ClassVar[str] = "controller"
    RANGES: typing.ClassVar[dict] = {
        "period": POSITIVE, "kp_distance": NON_NEGATIVE,
        "ki_distance": NON_NEGATIVE, "kp_heading": POSITIVE,
        "ki_heading": NON_NEGATIVE}

    period: float = 0.1
    """Update period of the controller's integrator (s); the paper's Δt.
    It must equal ``PlannerParams.dt`` (see :func:`rate_problems`)."""

    kp_distance: float = 0.0
    """Forward speed per metre of reference ahead of the robot (1/s); 0 (the
    default): 1/``period`` (:meth:`distance_gain`). 1/Δt covers the
    planner's step d_n in one period: the forward speed is kp · e_x, and
    with e_x = d_n that is d_n/Δt, the speed the planner planned (the
    paper's 10 · 0.004 = 0.04 m/s at Δt = 0.1 s). A fixed 10 at a lowered
    period drove at a half (0.05 s) or a fifth (0.02 s) of it."""

    def distance_gain(self) -> float:
        """The gain the controller applies: ``kp_distance``, or 1/period
        where it is 0 (exactly 10.0 at the paper's 0.1 s)."""
        return self.kp_distance or 1.0 / self.period

    ki_distance: float = 0.0
    """Integral gain on the along-track error (1/s²). Zero by default: the
    planner places each reference d_n ahead of the present pose (eqs. 5 and
    10), so the along-track error is d_n by construction, not a tracking
    error, and an integral of it would only wind up."""

    kp_heading: float = 2.0
    """Turn rate per radian of heading error (1/s)."""

    ki_heading: float = 1.0
    """Integral gain on the heading error (1/s²). Along a curved boundary
    the reference direction turns steadily; the integral removes the lag a
    proportional term alone would leave. With kp = 2, ki = 1 the sampled
    heading loop has a double pole at 0.9 (critically damped). Stiffer gains
    (kp = ki = 5 was tried) made the wheel speeds chatter between ±v_max
    in obstacle avoidance, where eq. (9)'s θ_f moves with the heading
    itself: mean |Δω| per tick 0.22-0.45 rad/s on the paper runs, against
    0.05-0.12 rad/s with these."""


EXTENDED_A_MAX = 1.0
"""Wheel acceleration bound (m/s²) of an ``extended`` robot with
``speed_rule`` on whose ``robot.a_max`` is left at 0 (loop/robots.py),
and the deceleration its stopping rule plans with: a realistic bound for
a Pioneer-class robot's motors, and the braking that lets the
0.65 m sonar range carry 1 m/s (planners/extended.py)."""


MULTIBODY_PATH_ERROR = 0.04
"""``robot.path_error`` (m) of an ``extended`` MultibodyPlant robot whose
``path_error`` is left at 0 (loop/robots.py): the shipped robot's
position ran up to 39 mm (99th percentile 27 mm, median 2 mm) from where
its logged wheel commands take a kinematic robot over 0.5 s, on the seven
paper runs of ``extended`` (the kinematic plant: 0.6 mm;
``tests/test_multibody_path_error.py`` measures it again). The tyres slip
when a wheel reverses, which a kinematic model of the robot does not
have; the stopping rule sweeps that much more where the map's path
leaves room (docs/multibody.md)."""


def wrap_angle(angle: float) -> float:
    """Wraps an angle (rad) into [-π, π)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


# --- Rules between fields and between groups -------------------------------

def body_radius_problems(robot: RobotParams, prefix: str = "robot"
                         ) -> Problems:
    if _positive(robot.body_radius, robot.half_axle) and (
            robot.body_radius < robot.half_axle):
        return [(_dotted(prefix, "body_radius"), f"the body disk (radius "
                 f"{robot.body_radius:g}) must contain both wheels "
                 f"(half_axle = {robot.half_axle:g})")]
    return []


def angle_range_problems(sonar: SonarParams, prefix: str = "sonar"
                         ) -> Problems:
    angles = sonar.angles_deg
    if not isinstance(angles, (list, tuple)):
        return []
    if not angles:
        return [(_dotted(prefix, "angles_deg"), "expected at least one "
                 "sensor angle, got none")]
    if len(angles) > MAX_SENSORS:
        return [(_dotted(prefix, "angles_deg"), f"{len(angles):,} sensors, "
                 f"more than the {MAX_SENSORS:,} allowed")]
    return [(f"{_dotted(prefix, 'angles_deg')}[{k}]",
             f"must be in [-180, 180], got {a:g}")
            for k, a in enumerate(angles)
            if _finite(a) and not -180.0 <= a <= 180.0]


def sonar_count_problems(sonar: SonarParams, prefix: str = "sonar"
                         ) -> Problems:
    """The paper planner's rule: its rules need the paper's eight sonars
    (``planners/paper.py``; the other planners read any ring)."""
    angles = sonar.angles_deg
    if isinstance(angles, (list, tuple)) and len(angles) != SONAR_COUNT:
        return [(_dotted(prefix, "angles_deg"), f"the paper planner needs "
                 f"the paper's eight sonars (its rules name them), got "
                 f"{len(angles)}; another planner reads another ring")]
    return []


def _positive(*values) -> bool:
    return all(_finite(x) and x > 0.0 for x in values)


def safety_distance_problems(planner: PlannerParams, sonar: SonarParams
                             ) -> Problems:
    p, s = planner, sonar
    if _positive(p.d_s, s.max_range) and p.d_s >= s.max_range:
        return [("planner.d_s", f"the safety distance d_s = {p.d_s:g} must "
                 f"be below the sonar range sonar.max_range (d_e) = "
                 f"{s.max_range:g}")]
    return []


MAX_TURN_PER_PERIOD = math.pi
"""The most a robot may turn in one planner period (rad), v_max·Δt/b (the
wheels at ±v_max, eq. (2)): half a turn. Choice: the judge follows turns
of up to a whole turn between two samples on the unwrapped heading
(:func:`~drake_adaptive.loop.judge.turns`), but the multibody robot's
heading is unwrapped to the branch nearest the last one
(``systems/multibody_pose.py``), which is right only below half a turn;
the paper's robot turns 0.24 rad a period at most."""


def speed_problems(planner: PlannerParams, robot: RobotParams) -> Problems:
    p, r = planner, robot
    problems = []
    if _positive(p.dt, r.v_max, r.half_axle) and \
            r.v_max * p.dt / r.half_axle > MAX_TURN_PER_PERIOD:
        problems.append(("robot.v_max", (
            f"the wheels at ±v_max = {r.v_max:g} m/s turn the robot "
            f"v_max·Δt/b = {r.v_max * p.dt / r.half_axle:.3g} rad in one "
            f"planner period Δt = {p.dt:g} s (b = robot.half_axle = "
            f"{r.half_axle:g} m), more than half a turn (π)")))
    if _positive(p.v_c, r.v_max) and p.v_c > r.v_max:
        problems.append(("planner.v_c", f"the self-rotation speed v_c = "
                         f"{p.v_c:g} exceeds the wheel limit robot.v_max = "
                         f"{r.v_max:g}"))
    if _positive(p.d_n, p.dt, r.v_max) and p.d_n / p.dt > r.v_max:
        problems.append(("planner.d_n", f"a motion step d_n = {p.d_n:g} per "
                         f"Δt = {p.dt:g} s is {p.d_n / p.dt:g} m/s, faster "
                         f"than the wheel limit robot.v_max = {r.v_max:g}"))
    return problems


def rate_problems(periods: dict) -> Problems:
    """One rate for the whole loop: every period in ``periods`` (field name
    -> seconds, e.g. ``{"planner.dt": 0.1, "sonar.period": 0.1}``) must
    equal the first. The planner steps on the sonar's sample and the plant
    integrates the controller's command over exactly one planner period;
    at another rate the sonar reads a stale pose or the controller
    integrates over a period that is not the plant's."""
    items = [(k, v) for k, v in periods.items() if _positive(v)]
    if not items:
        return []
    (first, period), problems = items[0], []
    for name, value in items[1:]:
        if value != period:
            problems.append((name, f"{value:g} s differs from {first} = "
                             f"{period:g} s: the sonar, planner, controller "
                             "and plant run at one rate"))
    return problems


def loop_periods(*, planner: PlannerParams = None, sonar: SonarParams = None,
                 controller: ControllerParams = None) -> dict:
    """The periods of a loop's parameter groups, for :func:`rate_problems`
    (the plant runs at ``planner.dt``)."""
    periods = {}
    if planner is not None:
        periods["planner.dt"] = planner.dt
    if sonar is not None:
        periods["sonar.period"] = sonar.period
    if controller is not None:
        periods["controller.period"] = controller.period
    return periods


def at_rate(dt: float, *, sonar: SonarParams = None,
            controller: ControllerParams = None
            ) -> tuple[SonarParams, ControllerParams]:
    """(sonar, controller) for a loop that runs at ``dt``: the defaults at
    that period where None is given; given ones are returned as they are
    (check them with :func:`rate_problems`)."""
    sonar = sonar if sonar is not None else SonarParams(period=dt)
    controller = controller if controller is not None else (
        ControllerParams(period=dt))
    return sonar, controller


def parameter_problems(*, robot: RobotParams = None,
                       sonar: SonarParams = None,
                       planner: PlannerParams = None,
                       controller: ControllerParams = None,
                       noise=None) -> Problems:
    """Every problem of a scenario's parameter groups (None: not checked),
    in the order a scenario file reports them: each group's field ranges,
    the sonar angles, the limits between fields and groups, the rates."""
    groups = (("robot", robot), ("sonar", sonar), ("planner", planner),
              ("controller", controller), ("noise", noise))
    problems = []
    for name, params in groups:
        if params is not None:
            problems += field_problems(params, params.RANGES, name)
    if sonar is not None:
        problems += angle_range_problems(sonar)
    if planner is not None and sonar is not None:
        problems += safety_distance_problems(planner, sonar)
    if planner is not None and robot is not None:
        problems += speed_problems(planner, robot)
    if robot is not None:
        problems += body_radius_problems(robot)
    problems += rate_problems(loop_periods(
        planner=planner, sonar=sonar, controller=controller))
    return problems


@dataclasses.dataclass
class WheelDriveParams(_Checked):
    """How a MultibodyPlant robot's wheels follow the controller's speeds
    (``systems/multibody_drive.py``; not in the paper, whose robot is the
    kinematics of eq. (2))."""

    GROUP: typing.ClassVar[str] = "wheel_drive"
    RANGES: typing.ClassVar[dict] = {"damping": POSITIVE}

    damping: float = 50.0
    """d (N·m·s/rad) of each wheel actuator's PD controller, run with
    p = 0 so that it is a velocity loop, τ = d (ω_d − ω), clipped by the
    actuator's effort limit. The plant's discrete solver applies it
    implicitly, so it stays stable at any d; at 5 the shipped 10 kg robot
    follows a step in wheel speed within about 0.1 s (one planner
    period)."""
