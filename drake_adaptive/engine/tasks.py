"""One run of a batch, named in plain values so that it crosses a process
(or machine) boundary: a :class:`Task` (a world and its start,
scenario-field overrides, a planner and a seed, and for a benchmark's run
its suite and runner); and :func:`run_task`, which turns it into its
:class:`~drake_adaptive.loop.rows.RunRow` (a crossing's: one per robot).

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
- a :class:`Scenario` held in memory (:class:`MemoryWorld`);
- any other object with a ``world_id``, a ``start`` and a ``key()`` that
  its task's runner understands (the crossings of
  :mod:`~drake_adaptive.benchmarks.crossing`).

A benchmark's run is more than a simulation (the BARN reference length,
the world's reachability for the body, the driven path; a navground peer
instead of our planner; several robots): its task names a *runner*, a
module-level function of the benchmarks (above this layer) that makes the
task's row and never raises. The engine itself only runs, counts and
records tasks, whoever runs them.
"""

import dataclasses
import hashlib
import json
import os
import time
import traceback
import typing

from drake_adaptive.loop.rows import RunRow
from drake_adaptive.planners import planner_names
from drake_adaptive.worlds.overrides import apply_overrides, parse_setting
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
    reach: typing.Optional[typing.Mapping] = dataclasses.field(
        default=None, compare=False)
    """The world's reachability for this body, known already
    (:mod:`~drake_adaptive.benchmarks.reach_cache`: ``reachable``,
    ``certain``, ``shortest_length``), so a benchmark's run does not
    compute it again; not part of the key (it follows from the world)."""
    robot: str = "kinematic"
    """The robot that drives (``simulate``'s ``robot``: ``kinematic`` or
    ``multibody``); part of the key only when not the kinematic one, so
    the kinematic runs keep their run ids (and resume)."""

    @property
    def world_id(self) -> str:
        from drake_adaptive.worlds.barn import barn_world_name
        return barn_world_name(self.index)

    def key(self) -> str:
        return (f"barn:{self.folder}:{self.index}:{self.body_radius}"
                + (f"#{self.digest}" if self.digest else "")
                + ("" if self.robot == "kinematic" else f":{self.robot}"))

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
    """One run to do. ``overrides`` maps dotted scenario fields
    (``planner.d_s``, ``sonar.beam_width_deg``, ``noise.range_sigma``,
    ``t_max``) to values; ``seed``, when given, is the noise seed
    (``noise.seed``) of the run, so several seeds of one world differ only
    where noise is on. ``runner`` (None: :func:`run_task` simulates the
    world's start itself) is a benchmark's module-level function
    ``runner(task)`` that returns the task's row (or a crossing's list of
    rows) and never raises; it is pickled by name to the workers."""

    world: World
    overrides: tuple = ()
    """``(name, value)`` pairs (a tuple keeps the task hashable); a dict,
    or ``FIELD=VALUE`` strings (``--set``), are accepted and converted."""
    planner: str = "paper"
    seed: typing.Optional[int] = None
    suite: str = ""
    """The benchmark suite of the run (its rows' ``suite``); "" outside
    one."""
    runner: typing.Optional[typing.Callable] = None

    def __post_init__(self):
        if isinstance(self.world, Scenario):
            object.__setattr__(self, "world", MemoryWorld(self.world))
        overrides = self.overrides
        if isinstance(overrides, dict):
            overrides = overrides.items()
        object.__setattr__(self, "overrides", tuple(
            parse_setting(o) if isinstance(o, str) else tuple(o)
            for o in overrides))

    @property
    def run_id(self) -> str:
        """Stable over processes and sessions: a hash of the world's key,
        the overrides, the planner and the seed (a sweep resumes on it),
        and a benchmark's suite and runner."""
        named = [self.world.key(), sorted(
            [name, value] for name, value in self.overrides),
            self.planner, self.seed]
        if self.suite or self.runner is not None:
            named += [self.suite, getattr(self.runner, "__qualname__", "")]
        text = json.dumps(named, sort_keys=True, default=str)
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

    def names(self) -> dict:
        """The row fields this task names: ``run_id``, suite, world,
        start, planner, seed and overrides."""
        return dict(run_id=self.run_id, suite=self.suite,
                    world=self.world.world_id, start_index=self.world.start,
                    planner=self.planner, seed=self.seed,
                    overrides=self.overrides)

    def failed(self, error: BaseException) -> RunRow:
        """The ``error`` row of this task when it could not end (its
        worker or child process died, or it could not be unpickled)."""
        return RunRow.error(describe_error(error), **self.names())


def with_planner(scenario: Scenario, kind: str) -> Scenario:
    """``scenario`` set to planner ``kind`` (the ``planner_kind`` field)."""
    if kind not in planner_names():
        raise ValueError(f"planner {kind!r}: unknown (known: "
                         f"{', '.join(planner_names())})")
    return dataclasses.replace(scenario, planner_kind=kind)


def run_task(task: Task):
    """Runs ``task``; never raises. Its
    :class:`~drake_adaptive.loop.rows.RunRow` holds what the task names
    (:meth:`Task.names`) and what the run measured; a run that raises has
    outcome ``error`` and the exception as its reason. A task with a
    runner returns what the runner returns."""
    if task.runner is not None:
        return task.runner(task)
    from drake_adaptive.loop.simulate import simulate
    began = time.perf_counter()
    names = task.names()
    try:
        try:
            scenario = task.scenario()
        except ValueError as e:
            # The world (a file read on the worker: a BARN world or path)
            # or an override cannot be used: bad input, not a bug.
            return RunRow.error(BAD_INPUT + " ".join(str(e).split()),
                                wall_time=time.perf_counter() - began,
                                **names)
        # The seed the run's noise had (the scenario's own if not set).
        names["seed"] = scenario.noise.seed
        row = simulate(scenario, task.world.start).row(**names)
    # pydrake raises a failed internal check as SystemExit, which is not an
    # Exception: catch it too, so the run is recorded, not the worker lost.
    except (Exception, SystemExit) as e:  # noqa: BLE001 -- recorded.
        row = RunRow.error(describe_error(e), **names)
    return row.replace(wall_time=time.perf_counter() - began)


def describe_error(e: BaseException) -> str:
    """One line: the exception and where it was raised."""
    frames = traceback.extract_tb(e.__traceback__)
    where = (f" ({os.path.basename(frames[-1].filename)}:{frames[-1].lineno})"
             if frames else "")
    text = " ".join(str(e).split())
    return f"{type(e).__name__}: {text}{where}"
