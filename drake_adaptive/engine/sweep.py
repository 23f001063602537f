"""Parameter sweeps: a spec of worlds x a grid of scenario-field values x
planners x seeds, every combination one run on the batch engine, one CSV
row per run appended (and flushed) as it finishes, so that a rerun of the
same spec skips every run already in the table (resume).

A spec (YAML)::

    worlds:
      files: [scenarios/fig8_u_shapes.yaml, "more/*.yaml"]  # globs; every start
      random: {seeds: [5000, 5001], size: 6.0, max_obstacles: 8, noise: false}
      barn: {folder: /work/data/BARN, indices: [0, 2, 4]}
    grid:                       # any scenario field, by dotted name
      planner.d_s: [0.15, 0.25]
      noise.range_sigma: [0.0, 0.02]
    set: {t_max: 300.0}         # fixed overrides for every run (optional)
    planners: [paper]           # optional, default [paper]
    seeds: [0, 1]               # noise seeds (noise.seed), optional

``seeds`` in ``random`` (a list, or ``{first: 5000, count: 20}``) are world
seeds; top-level ``seeds`` are noise seeds, so they only change runs whose
noise is on. Relative paths are relative to the spec's folder. A run's id
(the table's ``run_id``) is a hash of its world (file path as written after
the glob, random seed and options, or BARN folder and index), overrides,
planner and seed: the same spec gives the same ids in every session.
Choice: a run recorded as ``error`` counts as done (a rerun does not
retry it); delete its row to run it again.
"""

import csv
import dataclasses
import glob
import itertools
import json
import os
import typing

import yaml

from drake_adaptive.engine.tasks import (
    BarnWorld, MemoryWorld, RandomWorld, ROW_FIELDS, Task, apply_overrides,
    planner_names)
from drake_adaptive.worlds.random_worlds import WorldOptions

TABLE = "runs.csv"
MAX_SPEC_BYTES = 1 << 20
MAX_RUNS = 10_000_000


class SweepSpecError(ValueError):
    """A spec that cannot be used; ``problems`` holds one line each
    (``SPEC: field: what is wrong``)."""

    def __init__(self, problems):
        self.problems = list(problems)
        super().__init__("\n".join(self.problems))


@dataclasses.dataclass
class Spec:
    path: str
    worlds: list
    """Objects of :mod:`drake_adaptive.engine.tasks` (a world each)."""
    grid: dict
    fixed: dict
    planners: list
    seeds: list

    @property
    def parameters(self) -> list:
        """The swept fields, in the spec's order (the table's columns)."""
        return list(self.grid)

    def count(self) -> int:
        n = len(self.worlds) * len(self.planners) * len(self.seeds)
        for values in self.grid.values():
            n *= len(values)
        return n

    def tasks(self) -> typing.Iterator[Task]:
        """Every combination, lazily, in a fixed order."""
        names = self.parameters
        for world, values, planner, seed in itertools.product(
                self.worlds, itertools.product(
                    *(self.grid[n] for n in names)),
                self.planners, self.seeds):
            overrides = tuple(self.fixed.items()) + tuple(zip(names, values))
            yield Task(world, overrides, planner, seed)


class _UniqueKeyLoader(yaml.SafeLoader):
    """Safe YAML that refuses a key given twice (the last would win)."""


def _no_duplicates(loader, node, deep=False):
    keys = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in keys:
            raise yaml.constructor.ConstructorError(
                None, None, f"key {key!r} given twice", key_node.start_mark)
        keys.add(key)
    return loader.construct_mapping(node, deep)


_UniqueKeyLoader.add_constructor(
    yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _no_duplicates)

_TOP = ("worlds", "grid", "set", "planners", "seeds")
_WORLDS = ("files", "random", "barn")
_RANDOM = ("seeds", "size", "max_obstacles", "min_obstacles", "t_max",
           "noise")
_BARN = ("folder", "indices", "body_radius")


def load_spec(path) -> Spec:
    """Reads and checks a sweep spec; raises :class:`SweepSpecError` with
    every problem found."""
    path = os.fspath(path)
    problems = []

    def bad(field, message):
        problems.append(f"{path}: {field + ': ' if field else ''}{message}")

    try:
        if not os.path.isfile(path):
            raise SweepSpecError([f"{path}: not a regular file"])
        if os.path.getsize(path) > MAX_SPEC_BYTES:
            raise SweepSpecError([f"{path}: larger than {MAX_SPEC_BYTES} "
                                  "bytes; a spec is a few lines"])
        with open(path, encoding="utf-8") as f:
            raw = yaml.load(f, Loader=_UniqueKeyLoader)
    except OSError as e:
        raise SweepSpecError([f"{path}: {e.strerror}"]) from None
    except (yaml.YAMLError, UnicodeDecodeError, RecursionError) as e:
        detail = " ".join(str(e).split())
        raise SweepSpecError([f"{path}: not valid YAML ({detail})"]) from None
    if not isinstance(raw, dict):
        raise SweepSpecError([f"{path}: expected a mapping with keys "
                              f"{', '.join(_TOP)}"])
    _unknown(raw, _TOP, "", bad)
    base = os.path.dirname(os.path.abspath(path))
    worlds = _worlds(raw.get("worlds"), base, bad)
    grid = {}
    raw_grid = raw.get("grid", {}) or {}
    if not isinstance(raw_grid, dict):
        bad("grid", "expected a mapping of field: [values]")
        raw_grid = {}
    for name, values in raw_grid.items():
        if not isinstance(values, list) or not values:
            bad(f"grid.{name}", "expected a non-empty list of values")
            continue
        if len({json.dumps(v, sort_keys=True) for v in values}) < len(values):
            bad(f"grid.{name}", "a value is given twice")
        grid[str(name)] = values
    fixed = raw.get("set", {}) or {}
    if not isinstance(fixed, dict):
        bad("set", "expected a mapping of field: value")
        fixed = {}
    for name in set(fixed) & set(grid):
        bad(f"set.{name}", "also swept in grid")
    planners = raw.get("planners", ["paper"])
    if not isinstance(planners, list) or not planners:
        bad("planners", "expected a non-empty list of planner names")
        planners = []
    known = planner_names()
    for i, name in enumerate(planners):
        if name not in known:
            bad(f"planners[{i}]", f"unknown planner {name!r} (known: "
                f"{', '.join(known)})")
    seeds = raw.get("seeds", [None])
    if not isinstance(seeds, list) or not seeds:
        bad("seeds", "expected a non-empty list of integers")
        seeds = [None]
    for i, seed in enumerate(seeds):
        if seed is not None and not (isinstance(seed, int) and not
                                     isinstance(seed, bool)
                                     and 0 <= seed <= 2**32 - 1):
            bad(f"seeds[{i}]", f"expected an integer in 0..{2**32 - 1}, "
                f"got {seed!r}")
    if worlds:
        _check_values(worlds[0], grid, fixed, bad)
    spec = Spec(path=path, worlds=worlds, grid=grid, fixed=dict(fixed),
                planners=planners, seeds=seeds)
    if not problems and spec.count() > MAX_RUNS:
        bad("", f"{spec.count()} runs; at most {MAX_RUNS} in one sweep")
    if problems:
        raise SweepSpecError(problems)
    return spec


def _unknown(raw, known, prefix, bad):
    for key in raw:
        if key not in known:
            bad(f"{prefix}{key}", f"unknown field (known: "
                f"{', '.join(known)})")


def _index_list(value, field, bad):
    """A list of non-negative integers, or ``{first: F, count: N}``."""
    if isinstance(value, dict) and set(value) == {"first", "count"}:
        first, count = value["first"], value["count"]
        if (isinstance(first, int) and isinstance(count, int)
                and first >= 0 and 1 <= count <= MAX_RUNS):
            return list(range(first, first + count))
    elif isinstance(value, list) and value and all(
            isinstance(v, int) and not isinstance(v, bool) and v >= 0
            for v in value):
        if len(set(value)) == len(value):
            return value
        bad(field, "a value is given twice")
        return []
    bad(field, "expected a list of integers >= 0 or {first: F, count: N}")
    return []


def _worlds(raw, base, bad):
    if not isinstance(raw, dict) or not raw:
        bad("worlds", f"expected a mapping with one or more of "
            f"{', '.join(_WORLDS)}")
        return []
    _unknown(raw, _WORLDS, "worlds.", bad)
    worlds = []
    files = raw.get("files", [])
    if not isinstance(files, list):
        bad("worlds.files", "expected a list of paths or globs")
        files = []
    from drake_adaptive.worlds.scenario import ScenarioError, load_scenario
    for i, pattern in enumerate(files):
        if not isinstance(pattern, str):
            bad(f"worlds.files[{i}]", "expected a path or glob")
            continue
        full = os.path.join(base, pattern)
        paths = sorted(glob.glob(full)) if glob.has_magic(pattern) else (
            [full] if os.path.exists(full) else [])
        if not paths:
            bad(f"worlds.files[{i}]", f"no file matches {pattern!r}")
        for p in paths:
            try:
                scenario = load_scenario(p)
            except ScenarioError as e:
                for line in str(e).splitlines():
                    bad(f"worlds.files[{i}]", line)
                continue
            name = os.path.relpath(p, base)
            label = os.path.splitext(os.path.basename(p))[0]
            worlds += [MemoryWorld(scenario, k, name=name, label=label)
                       for k in range(len(scenario.starts))]
    if "random" in raw:
        worlds += _random_worlds(raw["random"], bad)
    if "barn" in raw:
        worlds += _barn_worlds(raw["barn"], base, bad)
    return worlds


def _random_worlds(raw, bad):
    if not isinstance(raw, dict) or "seeds" not in raw:
        bad("worlds.random", "expected a mapping with seeds (and optional "
            "size, max_obstacles, min_obstacles, t_max, noise)")
        return []
    _unknown(raw, _RANDOM, "worlds.random.", bad)
    seeds = _index_list(raw["seeds"], "worlds.random.seeds", bad)
    options = WorldOptions()
    for key in ("size", "max_obstacles", "min_obstacles", "t_max"):
        if key in raw:
            try:
                setattr(options, key, _number_like(
                    getattr(options, key), raw[key]))
            except TypeError as e:
                bad(f"worlds.random.{key}", str(e))
    if "max_obstacles" in raw and "min_obstacles" not in raw:
        options.min_obstacles = min(options.min_obstacles,
                                    options.max_obstacles)
    if not (options.size >= 2.0 and options.t_max > 0.0
            and 0 <= options.min_obstacles <= options.max_obstacles <= 1000):
        bad("worlds.random", "size must be at least 2 m, t_max positive and "
            "0 <= min_obstacles <= max_obstacles <= 1000")
    noise = raw.get("noise", False)
    if not isinstance(noise, bool):
        bad("worlds.random.noise", f"expected true or false, got {noise!r}")
    elif noise and seeds and max(seeds) > 2**32 - 1:
        bad("worlds.random.seeds", "with noise, seeds must be at most "
            f"{2**32 - 1}")
    return [RandomWorld(seed, options, bool(noise)) for seed in seeds]


def _number_like(current, value):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise TypeError(f"expected a number, got {value!r}")
    if isinstance(current, int):
        if not float(value).is_integer():
            raise TypeError(f"expected an integer, got {value!r}")
        return int(value)
    return float(value)


def _barn_worlds(raw, base, bad):
    if not isinstance(raw, dict) or "folder" not in raw or "indices" not in raw:
        bad("worlds.barn", "expected a mapping with folder and indices")
        return []
    _unknown(raw, _BARN, "worlds.barn.", bad)
    folder = raw["folder"]
    if not isinstance(folder, str):
        bad("worlds.barn.folder", "expected a path")
        return []
    folder = os.path.normpath(os.path.join(base, folder))
    if not os.path.isdir(folder):
        bad("worlds.barn.folder", f"{folder}: no such folder")
    indices = _index_list(raw["indices"], "worlds.barn.indices", bad)
    radius = raw.get("body_radius")
    if radius is not None and (isinstance(radius, bool) or not isinstance(
            radius, (int, float)) or not radius > 0):
        bad("worlds.barn.body_radius", f"expected a positive number, got "
            f"{radius!r}")
    return [BarnWorld(folder, i, radius) for i in indices]


def _check_values(world, grid, fixed, bad):
    """Every grid and set value applied to the first world and checked as
    a scenario is, so that a bad value is a spec error, not an error row."""
    from drake_adaptive.worlds.validation import check_scenario
    try:
        probe = world.scenario()
    except Exception as e:  # noqa: BLE001 -- reported as the world's.
        bad("worlds", f"{world.world_id}: cannot be built ({e})")
        return
    cases = [(f"set.{n}", n, v) for n, v in fixed.items()]
    cases += [(f"grid.{n}[{i}]", n, v) for n, values in grid.items()
              for i, v in enumerate(values)]
    for field, name, value in cases:
        try:
            scenario = apply_overrides(probe, [(name, value)])
        except (KeyError, TypeError) as e:
            bad(field, str(e.args[0]).split(": ", 1)[-1])
            continue
        for problem in check_scenario(scenario, "<probe>"):
            if problem.field == name or problem.field.startswith(name + "."):
                bad(field, problem.message)


# --- The table -----------------------------------------------------------

def columns(spec: Spec) -> list:
    head = list(ROW_FIELDS[:5])
    return head + spec.parameters + list(ROW_FIELDS[5:])


def done_run_ids(path, expected_columns) -> set:
    """The run ids already in the table at ``path`` (empty if none). A
    table of other columns (another spec's) is refused; a last line cut
    short by a crash is dropped (rewritten on the next append)."""
    if not os.path.exists(path):
        return set()
    with open(path, newline="", encoding="utf-8") as f:
        text = f.read()
    if text and not text.endswith("\n"):
        text = text[:text.rfind("\n") + 1]
        with open(path, "w", newline="", encoding="utf-8") as f:
            f.write(text)
    reader = csv.reader(text.splitlines())
    header = next(reader, None)
    if header is None:
        return set()
    if header != expected_columns:
        raise SweepSpecError([
            f"{path}: written by a sweep with other columns "
            f"({', '.join(header)}); use another --out for this spec"])
    return {row[0] for row in reader if len(row) == len(header)}


class TableWriter:
    """Appends one row per run and flushes it, so an interrupted sweep
    loses at most the runs in flight."""

    def __init__(self, path, names):
        new = not os.path.exists(path) or os.path.getsize(path) == 0
        self._file = open(path, "a", newline="", encoding="utf-8")
        self._writer = csv.DictWriter(self._file, fieldnames=names,
                                      extrasaction="ignore")
        if new:
            self._writer.writeheader()
            self._file.flush()

    def write(self, row):
        self._writer.writerow({k: _cell(v) for k, v in row.items()})
        self._file.flush()

    def close(self):
        self._file.close()


def _cell(value):
    if value is None:
        return ""
    if isinstance(value, (list, dict)):
        return json.dumps(value)
    return value


def run_sweep(spec: Spec, out: str, *, workers=None, scheduler=None,
              progress=None, on_result=None):
    """Runs every run of ``spec`` not yet in ``out/runs.csv``; returns
    ``(skipped, report)``. Raises ``BatchInterrupted`` like
    :func:`~drake_adaptive.engine.batch.run_batch`, with every finished row
    already in the table."""
    from drake_adaptive.engine.batch import run_batch
    os.makedirs(out, exist_ok=True)
    table = os.path.join(out, TABLE)
    names = columns(spec)
    done = done_run_ids(table, names)
    todo = (t for t in spec.tasks() if t.run_id not in done)
    remaining = spec.count() - len(done & {t.run_id for t in spec.tasks()})
    writer = TableWriter(table, names)

    def each(row):
        writer.write(row)
        if on_result is not None:
            on_result(row)

    try:
        report = run_batch(todo, workers=workers if remaining else 1,
                           scheduler=scheduler, progress=progress,
                           on_result=each, total=remaining, keep_rows=False)
    finally:
        writer.close()
    return spec.count() - remaining, report


def read_table(path) -> list:
    """The table's rows as dicts of strings."""
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))
