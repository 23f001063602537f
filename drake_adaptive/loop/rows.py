"""One run's row: :class:`RunRow`, the one type every producer of a result
builds (``simulate``, the batch engine's runs, the benchmarks' runs of our
planners and of the navground peer, crossings) and every consumer reads
(the batch engine's counts, the sweep's table and resume, ``barn --out``,
``compare --reuse``, summaries, figures, the command line).

A row holds plain values only (it crosses process boundaries). A number
that was not measured (a run that raised has no path length; a run
without a reference has no path ratio) is ``None``; a measured one keeps
its value, ``inf`` (no obstacle near) and ``nan`` (a mean over no wheel
step) included.

The files and lines the commands write are *views* of the row: a tuple of
columns, each naming the row's field it shows and how
(:data:`SIMULATE_COLUMNS`: ``simulate --json``; :data:`BATCH_COLUMNS`:
the batch engine's rows, a sweep's ``runs.csv``; :data:`BENCHMARK_COLUMNS`:
``barn``, ``crossing`` and ``compare`` JSON). :meth:`RunRow.as_dict` makes
a view's mapping and :meth:`RunRow.from_dict` reads one back (a sweep's
CSV cells as text, ``--reuse`` JSON as values). Choice: a view keeps the
columns and rounding its command has always written, so that a table of
an earlier version is read back and resumed as it was.
"""

import dataclasses
import math
import typing

import numpy as np

PATH_STEP = 0.05
"""Spacing (m) of the thinned path kept for figures."""

BARN_SPEED = 2.0
"""m/s: the speed the BARN challenge's optimal time is taken at."""


def known(value) -> bool:
    """``value`` is a measured, finite number (not None, nan or inf)."""
    return value is not None and math.isfinite(value)


def barn_score(success, time, reference_length, speed) -> float:
    """The BARN challenge's score of one run: 1_success · T_opt /
    clip(T, 2 T_opt, 8 T_opt), T_opt = ``reference_length`` / ``speed``
    (the dataset's path at that speed) and T the run's ``time`` to BARN's
    arrival (s). 0 for a failure; nan when T_opt is unknown or success
    was not judged (None), or a success has no time (a damaged row)."""
    if success is None or not (known(reference_length) and known(speed)
                               and reference_length > 0.0 and speed > 0.0):
        return math.nan
    if not success:
        return 0.0
    if time is None:
        return math.nan
    optimal = reference_length / speed
    return optimal / min(max(time, 2.0 * optimal), 8.0 * optimal)


def _ratio(length, reference) -> float:
    if not (known(reference) and reference > 0.0) or length is None:
        return math.nan
    return length / reference


@dataclasses.dataclass(frozen=True)
class RunRow:
    """One run, in plain values (see the module docstring for ``None``)."""

    # -- What was run -----------------------------------------------------
    suite: str = ""
    """The benchmark suite (``barn``, ``random``, ``paper``, ``crossing``,
    ``barn-reachability``); "" for a run outside one."""
    world: str = ""
    """Which world in its batch (``barn_12``, ``random_7``,
    ``fig8_u_shapes/S2``, ``crossing_3r_0of3/r1``, ``fig7:0``)."""
    scenario: str = ""
    """The scenario's own name (``simulate``'s column)."""
    start_index: int = 0
    """0-based (S1 is 0)."""
    planner: str = ""
    robot: str = ""
    """The robot's name in a diagram of several (``simulate_robots``)."""
    run_id: str = ""
    """The batch task's id (:attr:`~drake_adaptive.engine.tasks.Task.
    run_id`; a sweep resumes on it)."""
    seed: typing.Optional[int] = None
    """The run's noise seed (``noise.seed``)."""
    overrides: tuple = ()
    """``(dotted field, value)`` pairs set on the scenario (``--set``, a
    sweep's grid); a sweep's table has one column each."""

    # -- How it ended -----------------------------------------------------
    outcome: str = ""
    """One of the judge's ``OUTCOMES``, ``error`` (the run raised), or
    ``decided`` (a reachability row)."""
    reason: str = ""
    """One line on why the run ended where it did."""

    # -- What it measured -------------------------------------------------
    sim_time: typing.Optional[float] = None
    """Simulated time at the deciding sample (s)."""
    ticks: typing.Optional[int] = None
    """Planner periods simulated."""
    path_length: typing.Optional[float] = None
    """Length of the driven path (m)."""
    min_clearance: typing.Optional[float] = None
    """Smallest distance (m) between the swept body disk and any obstacle
    (or robot), on the true geometry; negative after a collision, inf with
    nothing near."""
    goal_miss: typing.Optional[float] = None
    """True distance (m) from the robot to the goal at the end."""
    mean_dv: typing.Optional[float] = None
    """Wheel smoothness: mean |Δv| (m/s per tick) over both applied wheel
    speeds (:func:`~drake_adaptive.loop.simulate.mean_dv`)."""
    wall_time: typing.Optional[float] = None
    """Wall time of the run (s): ``simulate``'s the Simulator's alone, a
    batch's or benchmark's the whole task's."""
    barn_time: typing.Optional[float] = None
    """BARN's arrival (s): first within the criteria's goal radius, no
    collision before (None: never)."""
    barn_success: typing.Optional[bool] = None
    """BARN's success rule (JudgeCriteria: within 1 m of the goal, no
    collision before, within 100 s); None: not judged."""
    start_pose: typing.Optional[tuple] = None
    """The true pose [u, v, θ] at the first sample."""
    goal: typing.Optional[tuple] = None
    """The goal [u, v] at the last sample."""
    end_pose: typing.Optional[tuple] = None
    """The true pose [u, v, θ] at the deciding sample."""
    path: tuple = ()
    """The driven path, thinned (:func:`thin_path`: [u, v] pairs), for
    figures; empty where not kept."""

    # -- What it is measured against (the benchmarks) ---------------------
    reference_length: typing.Optional[float] = None
    """The suite's reference (BARN: the dataset's path; crossings: the
    straight way; else the grid path of
    :mod:`~drake_adaptive.worlds.reachability`)."""
    shortest_length: typing.Optional[float] = None
    """The shortest way the body fits through (the conservative grid path
    of :mod:`~drake_adaptive.worlds.reachability`, an upper bound within
    some 8 % of the true one)."""
    reachable: typing.Optional[bool] = None
    """None: not decided (counted as reachable)."""
    reachability_certain: typing.Optional[bool] = None
    v_max: typing.Optional[float] = None
    """The robot's wheel speed bound (m/s): BARN's score at its own
    speed."""

    @property
    def path_ratio(self) -> float:
        """Path length over the suite's reference length (nan: no
        reference)."""
        return _ratio(self.path_length, self.reference_length)

    @property
    def shortest_ratio(self) -> float:
        """Path length over the grid's shortest way for the body."""
        return _ratio(self.path_length, self.shortest_length)

    @property
    def barn_score(self) -> float:
        """BARN's score with T_opt at the robot's own v_max."""
        return barn_score(self.barn_success, self.barn_time,
                          self.reference_length, self.v_max)

    @property
    def barn_score_2ms(self) -> float:
        """BARN's score with T_opt at the challenge's 2 m/s."""
        return barn_score(self.barn_success, self.barn_time,
                          self.reference_length, BARN_SPEED)

    @property
    def decided_unreachable(self) -> bool:
        """The world is proved unreachable for the body: the one reason a
        run leaves the success denominator."""
        return self.reachable is False and self.reachability_certain is True

    def replace(self, **changes) -> "RunRow":
        """A copy with ``changes``."""
        return dataclasses.replace(self, **changes)

    def as_dict(self, columns) -> dict:
        """The row as the mapping of view ``columns`` (one of the
        ``*_COLUMNS``), in its order; a view with :data:`OVERRIDES` has
        the overrides there, one column each."""
        out = {}
        for column in columns:
            if column is OVERRIDES:
                out.update(self.overrides)
                continue
            name, field, how = column
            if how == "optional" and not getattr(self, field):
                continue
            out[name] = _FORMATS[how](getattr(self, field))
        return out

    @classmethod
    def from_dict(cls, values: dict, columns, *, text: bool = False,
                  path=()) -> "RunRow":
        """The row of a mapping written by :meth:`as_dict` with
        ``columns``; ``text``: the values are CSV cells (strings, "" for
        None). Columns the view derives (``path_ratio``…) are ignored; in
        a view with :data:`OVERRIDES`, every column it does not name is an
        override (its value kept as given). ``path``: the thinned path,
        stored apart."""
        named = {column[0]: column for column in columns
                 if column is not OVERRIDES}
        fields = {}
        overrides = []
        for key, value in values.items():
            column = named.get(key)
            if column is None:
                if OVERRIDES in columns:
                    overrides.append((key, value))
                continue
            field = column[1]
            if field in _DERIVED:
                continue
            fields[field] = _parse(field, value) if text else _read(
                field, value)
        return cls(overrides=tuple(overrides),
                   path=tuple(tuple(p) for p in path), **fields)

    @classmethod
    def error(cls, reason: str, **fields) -> "RunRow":
        """The row of a run that raised (a bug, or bad input): outcome
        ``error``, nothing measured."""
        return cls(outcome="error", reason=reason, **fields)


OVERRIDES = ("*overrides*",)
"""The place of the overrides' columns in a view."""

_DERIVED = {"path_ratio", "shortest_ratio", "barn_score", "barn_score_2ms"}


def _plain(value):
    """JSON-ready: a float rounded to 6 places, None for nan or inf."""
    if isinstance(value, float):
        return round(value, 6) if math.isfinite(value) else None
    return value


_FORMATS = {
    "exact": lambda v: v,
    "optional": lambda v: v,
    "plain": _plain,
    "list": lambda v: None if v is None else list(v),
    "plain list": lambda v: None if v is None else [_plain(x) for x in v],
}


_INTS = {"start_index", "ticks", "seed"}
_BOOLS = {"barn_success", "reachable", "reachability_certain"}
_TUPLES = {"start_pose", "goal", "end_pose"}


def _read(field, value):
    """A JSON value of ``field`` as the row holds it (a pose: a tuple)."""
    if value is not None and field in _TUPLES:
        return tuple(value)
    return value


def _parse(field, text: str):
    """A CSV cell of ``field`` as the row holds it ("" is None); a cell
    that is not of the field's kind raises ``ValueError`` naming it."""
    if field in ("suite", "world", "scenario", "planner", "robot", "run_id",
                 "outcome", "reason"):
        return text
    if text == "":
        return None
    if field in _BOOLS:
        if text not in ("True", "False"):
            raise ValueError(f"{field}: expected True or False, got "
                             f"{text[:40]!r}")
        return text == "True"
    kind, what = (int, "an integer") if field in _INTS else (
        float, "a number")
    try:
        return kind(text)
    except ValueError:
        raise ValueError(f"{field}: expected {what}, got {text[:40]!r}"
                         ) from None


SIMULATE_COLUMNS = (
    ("scenario", "scenario", "exact"),
    ("start_index", "start_index", "exact"),
    ("start", "start_pose", "list"), ("goal", "goal", "list"),
    ("outcome", "outcome", "exact"), ("reason", "reason", "exact"),
    ("sim_time", "sim_time", "plain"), ("ticks", "ticks", "exact"),
    ("path_length", "path_length", "plain"),
    ("min_clearance", "min_clearance", "plain"),
    ("goal_miss", "goal_miss", "plain"),
    ("wall_time", "wall_time", "plain"),
    ("end_pose", "end_pose", "plain list"),
    ("barn_time", "barn_time", "plain"),
    ("barn_success", "barn_success", "exact"),
    ("mean_dv", "mean_dv", "plain"),
    ("robot", "robot", "optional"))
"""``simulate --json``: one object per run (``start`` is the start pose;
``robot`` only in a diagram of several); numbers rounded to 6 places, null
for inf (no obstacle near) and nan."""

BATCH_COLUMNS = (
    ("run_id", "run_id", "exact"), ("world", "world", "exact"),
    ("start", "start_index", "exact"), ("planner", "planner", "exact"),
    ("seed", "seed", "exact"), OVERRIDES,
    ("outcome", "outcome", "exact"), ("goal_miss", "goal_miss", "exact"),
    ("sim_time", "sim_time", "exact"),
    ("path_length", "path_length", "exact"),
    ("min_clearance", "min_clearance", "exact"),
    ("mean_dv", "mean_dv", "exact"), ("wall_time", "wall_time", "exact"),
    ("reason", "reason", "exact"))
"""The batch engine's rows (``random``, a sweep's ``runs.csv``: one column
per swept or set field after ``seed``); numbers exact (a CSV cell is
Python's ``str`` of the float), None (an empty cell) where not
measured."""

BENCHMARK_COLUMNS = (
    ("suite", "suite", "exact"), ("world", "world", "exact"),
    ("planner", "planner", "exact"), ("outcome", "outcome", "exact"),
    ("reason", "reason", "exact"), ("sim_time", "sim_time", "plain"),
    ("path_length", "path_length", "plain"),
    ("reference_length", "reference_length", "plain"),
    ("shortest_length", "shortest_length", "plain"),
    ("min_clearance", "min_clearance", "plain"),
    ("reachable", "reachable", "exact"),
    ("reachability_certain", "reachability_certain", "exact"),
    ("wall_time", "wall_time", "plain"),
    ("barn_success", "barn_success", "exact"),
    ("barn_time", "barn_time", "plain"), ("v_max", "v_max", "plain"),
    ("mean_dv", "mean_dv", "plain"),
    ("path_ratio", "path_ratio", "plain"),
    ("shortest_ratio", "shortest_ratio", "plain"),
    ("barn_score", "barn_score", "plain"),
    ("barn_score_2ms", "barn_score_2ms", "plain"))
"""``barn``, ``crossing`` and ``compare`` rows (JSON lines,
``barn_<planner>.json``, ``comparison.json``, ``barn --out``'s
``rows.jsonl``); numbers rounded to 6 places, null where not measured or
not finite; the four ratios and scores derived."""


def thin_path(points, step: float = PATH_STEP) -> tuple:
    """Every point at least ``step`` past the last kept one, and the end,
    rounded to 0.1 mm."""
    points = np.asarray(points)
    if not len(points):
        return ()
    kept = [points[0]]
    for point in points[1:]:
        if math.dist(point, kept[-1]) >= step:
            kept.append(point)
    if not np.array_equal(kept[-1], points[-1]):
        kept.append(points[-1])
    return tuple((round(float(u), 4), round(float(v), 4)) for u, v in kept)
