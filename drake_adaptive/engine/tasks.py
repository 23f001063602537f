"""One run of a batch, named in plain values so that it crosses a process
(or machine) boundary: a world, scenario-field overrides, a planner kind
and a seed; and :func:`run_task`, which turns it into one table row.

A world is one of

- :class:`FileWorld`: a scenario file, read where the run happens (so the
  file must be at the same path on every worker; a sweep reads its files
  once and ships the :class:`Scenario` instead);
- :class:`RandomWorld`: a seed and :class:`WorldOptions`
  (``random_worlds.random_world``), optionally with the ``random --noise``
  noise seeded by the world's seed;
- :class:`BarnWorld`: a BARN folder and a world index
  (``drake_adaptive.worlds.barn.load_barn_scenario``, imported only when a
  BARN world is run; the folder must be at the same path on every worker);
- a :class:`Scenario` held in memory.

A :class:`CallTask` is the other kind of task: a module-level function and
its plain arguments, for a run whose row is more than :func:`run_task`'s
(the ``barn`` benchmark's reference length, reachability and driven path,
or a navground peer's run); the function makes its own row and never raises.
"""

import dataclasses
import hashlib
import json
import math
import os
import time
import traceback
import typing

from drake_adaptive.planners import planner_names
from drake_adaptive.worlds.overrides import apply_overrides
from drake_adaptive.worlds.random_worlds import WorldOptions, noisy, random_world
from drake_adaptive.worlds.scenario import Scenario

ERROR = "error"
"""Outcome of a run that raised instead of ending (a bug, never expected)."""

BAD_INPUT = "bad input: "
"""The reason of an ``error`` row whose world could not be read or built
(a file that cannot be used, an override that does not fit it): the batch
commands end with exit status 2 and a line naming those worlds."""


@dataclasses.dataclass(frozen=True)
class FileWorld:
    path: str
    start: int = 0

    @property
    def world_id(self) -> str:
        stem = os.path.splitext(os.path.basename(self.path))[0]
        return f"{stem}:{self.start}"

    def key(self) -> str:
        return f"file:{self.path}:{self.start}"

    def scenario(self) -> Scenario:
        from drake_adaptive.worlds.scenario import load_scenario
        return load_scenario(self.path)


@dataclasses.dataclass(frozen=True)
class RandomWorld:
    seed: int
    options: WorldOptions = dataclasses.field(default_factory=WorldOptions)
    noise: bool = False
    """The ``random --noise`` noise (``random_worlds.noisy(seed)``)."""
    start: int = 0

    @property
    def world_id(self) -> str:
        return f"random_{self.seed}"

    def key(self) -> str:
        options = json.dumps(dataclasses.asdict(self.options),
                             sort_keys=True)
        return f"random:{self.seed}:{options}:noise={self.noise}"

    def scenario(self) -> Scenario:
        return random_world(self.seed, self.options,
                            noise=noisy(self.seed) if self.noise else None)


@dataclasses.dataclass(frozen=True)
class BarnWorld:
    folder: str
    index: int
    body_radius: typing.Optional[float] = None
    start: int = 0
    digest: str = ""
    """A hash of the world and path files' bytes, if known (a sweep's):
    part of the key, so an edited world does not keep its old rows."""

    @property
    def world_id(self) -> str:
        from drake_adaptive.worlds.barn import barn_world_name
        return barn_world_name(self.index)

    def key(self) -> str:
        return (f"barn:{self.folder}:{self.index}:{self.body_radius}"
                + (f"#{self.digest}" if self.digest else ""))

    def scenario(self) -> Scenario:
        # Written in parallel by the BARN work; imported only when needed.
        from drake_adaptive.worlds.barn import load_barn_scenario
        return load_barn_scenario(self.folder, self.index,
                                  body_radius=self.body_radius)


@dataclasses.dataclass(frozen=True)
class MemoryWorld:
    """A :class:`Scenario` held in memory; ``key`` names it for resume (by
    default its name and start)."""

    value: Scenario
    start: int = 0
    name: str = ""
    label: str = ""
    """The table's world column (default: the scenario's name)."""

    @property
    def world_id(self) -> str:
        return f"{self.label or self.value.name}:{self.start}"

    def key(self) -> str:
        return f"memory:{self.name or self.value.name}:{self.start}"

    def scenario(self) -> Scenario:
        return self.value


World = typing.Union[FileWorld, RandomWorld, BarnWorld, MemoryWorld]


@dataclasses.dataclass(frozen=True)
class Task:
    """One run. ``overrides`` maps dotted scenario fields (``planner.d_s``,
    ``sonar.beam_width_deg``, ``noise.range_sigma``, ``t_max``) to values;
    ``seed``, when given, is the noise seed (``noise.seed``) of the run, so
    several seeds of one world differ only where noise is on."""

    world: World
    overrides: tuple = ()
    """``(name, value)`` pairs (a tuple keeps the task hashable); a dict
    is accepted and converted."""
    planner: str = "paper"
    seed: typing.Optional[int] = None

    def __post_init__(self):
        if isinstance(self.world, Scenario):
            object.__setattr__(self, "world", MemoryWorld(self.world))
        if isinstance(self.overrides, dict):
            object.__setattr__(self, "overrides",
                               tuple(self.overrides.items()))

    @property
    def run_id(self) -> str:
        """Stable over processes and sessions: a hash of the world's key,
        the overrides, the planner and the seed (resume keys on it)."""
        text = json.dumps([self.world.key(), sorted(
            [name, value] for name, value in self.overrides),
            self.planner, self.seed], sort_keys=True, default=str)
        return hashlib.sha1(text.encode()).hexdigest()[:16]

    def scenario(self) -> Scenario:
        """The world with the overrides, planner and seed applied, checked
        like a scenario file (``validate_scenario``)."""
        from drake_adaptive.worlds.validation import validate_scenario
        scenario = apply_overrides(self.world.scenario(), self.overrides)
        if self.seed is not None:
            scenario = apply_overrides(scenario, [("noise.seed", self.seed)])
        scenario = with_planner(scenario, self.planner)
        validate_scenario(scenario, self.world.world_id)
        return scenario


@dataclasses.dataclass(frozen=True)
class CallTask:
    """``function(*args)`` as one run of a batch. ``function`` is a
    module-level function (it is pickled by name to the workers) that
    returns its own row (a dict, or an object with an ``outcome``) and
    never raises; ``failed(error)`` is the row of a run that could not
    end (its worker died): ``failure(*args, error=error)``."""

    function: typing.Callable
    args: tuple
    name: str
    """Names the run (the dask key, and its ``run_id``)."""
    failure: typing.Callable

    @property
    def run_id(self) -> str:
        return hashlib.sha1(self.name.encode()).hexdigest()[:16]

    def run(self):
        return self.function(*self.args)

    def failed(self, error: BaseException):
        return self.failure(*self.args, error=error)


def with_planner(scenario: Scenario, kind: str) -> Scenario:
    """``scenario`` set to planner ``kind`` (the ``planner_kind`` field)."""
    if kind not in planner_names():
        raise ValueError(f"planner {kind!r}: unknown (known: "
                         f"{', '.join(planner_names())})")
    return dataclasses.replace(scenario, planner_kind=kind)


ROW_FIELDS = ("run_id", "world", "start", "planner", "seed", "outcome",
              "goal_miss", "sim_time", "path_length", "min_clearance",
              "mean_dv", "wall_time", "reason")
"""The columns of every row, before the overridden parameters (one column
each, named by the dotted field). ``mean_dv``: wheel smoothness, the mean
|Δv| of the applied wheel speeds per tick (m/s)."""


def _goal_miss(result, scenario) -> float:
    miss = getattr(result, "goal_miss", None)
    if miss is not None:
        return float(miss)
    # Before the judge reports it: the true end pose against the object.
    end = result.end_pose
    return math.hypot(end[0] - scenario.goal[0], end[1] - scenario.goal[1])


def run_task(task: Task) -> dict:
    """Runs ``task``; never raises. The row has :data:`ROW_FIELDS` and the
    overrides (by dotted name); a run that raises has outcome ``error`` and
    the exception as its reason. A :class:`CallTask` returns its own row."""
    if isinstance(task, CallTask):
        return task.run()
    from drake_adaptive.loop.simulate import simulate
    began = time.perf_counter()
    row = dict.fromkeys(ROW_FIELDS)
    row.update(run_id=task.run_id, world=task.world.world_id,
               start=task.world.start, planner=task.planner, seed=task.seed,
               **dict(task.overrides))
    try:
        try:
            scenario = task.scenario()
        except ValueError as e:
            # The world (a file read on the worker: a BARN world or path)
            # or an override cannot be used: bad input, not a bug.
            row.update(outcome=ERROR, reason=BAD_INPUT + " ".join(
                str(e).split()), wall_time=time.perf_counter() - began)
            return row
        row["seed"] = scenario.noise.seed
        result = simulate(scenario, task.world.start)
        row.update(outcome=result.outcome, reason=result.reason,
                   goal_miss=_goal_miss(result, scenario),
                   sim_time=result.sim_time, path_length=result.path_length,
                   min_clearance=result.min_clearance,
                   mean_dv=result.mean_dv)
    # pydrake raises a failed internal check as SystemExit, which is not an
    # Exception: catch it too, so the run is recorded, not the worker lost.
    except (Exception, SystemExit) as e:  # noqa: BLE001 -- recorded.
        row.update(outcome=ERROR, reason=describe_error(e))
    row["wall_time"] = time.perf_counter() - began
    return row


def describe_error(e: BaseException) -> str:
    """One line: the exception and where it was raised."""
    frames = traceback.extract_tb(e.__traceback__)
    where = (f" ({os.path.basename(frames[-1].filename)}:{frames[-1].lineno})"
             if frames else "")
    text = " ".join(str(e).split())
    return f"{type(e).__name__}: {text}{where}"
