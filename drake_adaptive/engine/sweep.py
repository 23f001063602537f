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
import io
import itertools
import json
import math
import os
import typing


from drake_adaptive.engine.tasks import (
    BarnWorld, MemoryWorld, RandomWorld, Task, apply_overrides,
    planner_names)
from drake_adaptive.engine.tables import AppendLock, TableError
from drake_adaptive.loop.rows import BATCH_COLUMNS, OVERRIDES, RunRow
from drake_adaptive.worlds.random_worlds import WorldOptions

TABLE = "runs.csv"
MAX_SPEC_BYTES = 1 << 20
MAX_RUNS = 1_000_000
"""Most runs in one sweep (the product of worlds, grid values, planners
and seeds): some days of a 100-core cluster at a second a run."""

MAX_GRID_VALUES = 1000
"""Most grid values in all (each is tried on the first world while the
spec is read, a scenario check each)."""

MAX_PROBLEMS = 20
"""Most problem lines a spec error prints (then a count of the rest)."""

MAX_FILES = 1000
"""Most scenario files one ``worlds.files`` entry may match (each is read
and held while the spec is read, up to 4 MiB)."""

MAX_FILES_BYTES = 64 * 1024 * 1024
"""Most bytes of scenario files in one sweep (all are held in memory)."""


class SweepSpecError(ValueError):
    """A spec that cannot be used; ``problems`` holds one line each
    (``SPEC: field: what is wrong``)."""

    def __init__(self, problems):
        self.problems = list(problems)
        shown = self.problems[:MAX_PROBLEMS]
        if len(self.problems) > MAX_PROBLEMS:
            shown.append(f"... and {len(self.problems) - MAX_PROBLEMS:,} "
                         "more problems")
        super().__init__("\n".join(shown))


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

    # The scenario reader's bounds (worlds/yaml_file.py): a regular file
    # of at most MAX_SPEC_BYTES, nesting and alias expansion counted, text
    # keys given once.
    from drake_adaptive.worlds import yaml_file
    from drake_adaptive.worlds.files import FileRefused, read_bounded
    try:
        text = read_bounded(path, MAX_SPEC_BYTES, "a sweep spec").decode(
            "utf-8")
    except FileRefused as e:
        raise SweepSpecError([str(e)]) from None
    except UnicodeDecodeError:
        raise SweepSpecError([f"{path}: not a YAML file (not UTF-8 text)"]
                             ) from None
    raw, read_problems = yaml_file.parse(text, path)
    if read_problems:
        raise SweepSpecError([str(p) for p in read_problems])
    odd = _odd_value(raw)
    if odd:
        raise SweepSpecError([f"{path}: {odd}"])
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
        elif name in planners[:i]:
            # Refused, not merged: two entries would be two runs of one
            # run_id, and the table would refuse every later sweep.
            bad(f"planners[{i}]", f"{name!r} is given twice")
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
        elif seed in seeds[:i]:
            bad(f"seeds[{i}]", f"{seed!r} is given twice")
    spec = Spec(path=path, worlds=worlds, grid=grid, fixed=dict(fixed),
                planners=planners, seeds=seeds)
    # Counted before any value is tried on a world: each try builds and
    # checks a scenario.
    values = sum(len(v) for v in grid.values())
    if values > MAX_GRID_VALUES:
        bad("grid", f"{values:,} values, more than the {MAX_GRID_VALUES:,} "
            "a sweep's grid may have")
    elif spec.count() > MAX_RUNS:
        bad("", f"{spec.count():,} runs; at most {MAX_RUNS:,} in one sweep")
    elif worlds:
        _check_values(worlds[0], grid, fixed, bad)
    if problems:
        raise SweepSpecError(problems)
    return spec


def _odd_value(data, field="") -> str:
    """Why ``data`` holds something other than text, numbers, booleans,
    null, lists and mappings (a date, bytes: YAML's other scalars), or
    ``""``. Iterative: the reader has bounded the size already."""
    stack = [(data, field)]
    while stack:
        value, where = stack.pop()
        if isinstance(value, dict):
            stack += [(v, f"{where}.{k}" if where else str(k))
                      for k, v in value.items()]
        elif isinstance(value, list):
            stack += [(v, f"{where}[{i}]") for i, v in enumerate(value)]
        elif value is not None and not isinstance(
                value, (str, int, float, bool)):
            return (f"{where}: a {type(value).__name__} value; a spec holds "
                    "numbers, text, true/false, lists and mappings")
    return ""


def _unknown(raw, known, prefix, bad):
    for key in raw:
        if key not in known:
            bad(f"{prefix}{key}", f"unknown field (known: "
                f"{', '.join(known)})")


def _integer(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _index_list(value, field, bad):
    """A list of non-negative integers, or ``{first: F, count: N}``."""
    if isinstance(value, dict) and set(value) == {"first", "count"}:
        first, count = value["first"], value["count"]
        if (_integer(first) and _integer(count) and 0 <= first < 2**63
                and 1 <= count <= MAX_RUNS):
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
    total_bytes = [0]
    given = {}
    for i, pattern in enumerate(files):
        if not isinstance(pattern, str):
            bad(f"worlds.files[{i}]", "expected a path or glob")
            continue
        full = os.path.join(base, pattern)
        paths = sorted(glob.glob(full)) if glob.has_magic(pattern) else (
            [full] if os.path.exists(full) else [])
        if not paths:
            bad(f"worlds.files[{i}]", f"no file matches {pattern!r}")
        if len(paths) > MAX_FILES:
            bad(f"worlds.files[{i}]", f"{pattern!r} matches {len(paths):,} "
                f"files, more than the {MAX_FILES:,} a sweep may read")
            continue
        for p in paths:
            real = os.path.realpath(p)
            if real in given:
                bad(f"worlds.files[{i}]", f"{os.path.relpath(p, base)} is "
                    f"given twice (also by worlds.files[{given[real]}])")
                continue
            given[real] = i
            total_bytes[0] += os.path.getsize(p) if os.path.isfile(p) else 0
            if total_bytes[0] > MAX_FILES_BYTES:
                bad(f"worlds.files[{i}]", f"the scenario files come to more "
                    f"than the {MAX_FILES_BYTES:,} bytes a sweep may read")
                return worlds
            try:
                scenario = load_scenario(p)
            except ScenarioError as e:
                for line in str(e).splitlines():
                    bad(f"worlds.files[{i}]", line)
                continue
            # The run id keys on the file's content too: an edited file
            # does not keep the rows of its old version.
            name = f"{os.path.relpath(p, base)}#{_content_hash(p)}"
            label = os.path.splitext(os.path.basename(p))[0]
            worlds += [MemoryWorld(scenario, k, name=name, label=label)
                       for k in range(len(scenario.starts))]
    if "random" in raw:
        worlds += _random_worlds(raw["random"], bad)
    if "barn" in raw:
        worlds += _barn_worlds(raw["barn"], base, bad)
    return worlds


def _content_hash(path) -> str:
    import hashlib
    from drake_adaptive.worlds.files import read_bounded
    from drake_adaptive.worlds.yaml_file import MAX_FILE_BYTES
    data = read_bounded(path, MAX_FILE_BYTES, "a scenario file")
    return hashlib.sha256(data).hexdigest()[:16]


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
    return [BarnWorld(folder, i, radius, digest=_barn_hash(folder, i))
            for i in indices]


def _barn_hash(folder, index) -> str:
    """SHA-256 (16 hex digits) of BARN world ``index``'s world and path
    files, each read within its cap; "" when one cannot be read (its runs
    are then bad input, reported as they fail)."""
    import hashlib
    from drake_adaptive.worlds.barn import (
        MAX_PATH_BYTES, path_file, world_path)
    from drake_adaptive.worlds.files import FileRefused, read_bounded
    from drake_adaptive.worlds.gazebo import MAX_WORLD_BYTES
    digest = hashlib.sha256()
    try:
        digest.update(read_bounded(world_path(folder, index),
                                   MAX_WORLD_BYTES, "a world file"))
        digest.update(read_bounded(path_file(folder, index),
                                   MAX_PATH_BYTES, "a reference path file"))
    except FileRefused:
        return ""
    return digest.hexdigest()[:16]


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
    """The table's header: the batch view's columns
    (:data:`~drake_adaptive.loop.rows.BATCH_COLUMNS`), the swept fields
    where it puts the overrides."""
    names = []
    for column in BATCH_COLUMNS:
        names += spec.parameters if column is OVERRIDES else [column[0]]
    return names


def table_row(record: dict) -> RunRow:
    """The :class:`~drake_adaptive.loop.rows.RunRow` of a table's record
    (its cells as text; a swept field's value stays text)."""
    return RunRow.from_dict(record, BATCH_COLUMNS, text=True)


def _csv_line(values) -> str:
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerow(values)
    return buffer.getvalue()


def table_rows(lines, path, expected_columns) -> list[RunRow]:
    """The rows of a table's ``(line number, text)`` lines
    (:meth:`~drake_adaptive.engine.tables.AppendLock.read`), checked: a
    header of other columns (another spec's table), a row of the wrong
    width, a cell that is not of its column's kind, a quote left open or
    a run id given twice is a
    :class:`~drake_adaptive.engine.tables.TableError` naming the line."""
    if not lines:
        return []
    text = "".join(line + "\n" for _, line in lines)
    numbers = [n for n, _ in lines]
    reader = csv.reader(io.StringIO(text, newline=""))
    try:
        header = next(reader)
        records = list(reader)
    except csv.Error as e:
        raise TableError(f"{path}: line {numbers[min(reader.line_num, len(numbers)) - 1]}: "
                         f"not CSV ({e}); the table is left as it was: "
                         "fix or delete that line") from None
    if reader.line_num != len(lines):  # A quoted newline joined lines.
        raise TableError(f"{path}: a quoted field spans lines; the table "
                         "is left as it was: fix or delete those lines")
    if header != expected_columns:
        raise TableError(
            f"{path}: written by a sweep with other columns "
            f"({', '.join(header)[:200]}); use another --out for this spec")
    rows, seen = [], {}
    for number, record in zip(numbers[1:], records):
        if len(record) != len(header):
            raise TableError(
                f"{path}: line {number}: {len(record)} fields, expected "
                f"{len(header)}; the table is left as it was: fix or "
                "delete that line")
        if record[0] in seen:
            raise TableError(
                f"{path}: line {number}: run {record[0]} is also on line "
                f"{seen[record[0]]}; the table is left as it was: delete "
                "one of them")
        seen[record[0]] = number
        try:
            rows.append(table_row(dict(zip(header, record))))
        except ValueError as e:
            raise TableError(f"{path}: line {number}: {e}; the table is "
                             "left as it was: fix or delete that line"
                             ) from None
    return rows


def _cell(value):
    if value is None:
        return ""
    if isinstance(value, (list, dict)):
        return json.dumps(value)
    if isinstance(value, float):
        return number_text(value)
    return value


def number_text(x: float) -> str:
    """``x`` at the precision it carries: the shortest text that reads
    back as ``x`` rounded to 12 significant digits. A time of 219 ticks of
    0.1 s is 21.900000000000002 in binary and 21.9 here; no simulated
    quantity is known to 12 digits, so nothing measured is lost."""
    if not math.isfinite(x):
        return repr(x)
    return repr(float(f"{x:.12g}"))


def run_label(row, *, seeded: bool = False) -> str:
    """A run of a sweep as a person reads it: the world with its start
    named S1, S2, ... (the table's ``world`` is ``three:0``), the planner,
    the swept and set fields, and the noise seed only when ``seeded`` (the
    spec lists noise seeds: without them the seed is the scenario's own,
    and with noise off it changes nothing)."""
    world = row.world
    stem, _, start = world.rpartition(":")
    if stem and start.isdigit():
        world = f"{stem} S{int(start) + 1}"
    params = " ".join(f"{k}={v}" for k, v in row.overrides
                      if "." in k or k == "t_max")
    seed = f" seed {row.seed}" if seeded and row.seed is not None else ""
    return f"{world} {row.planner}{seed}" + (f" {params}" if params else "")


def run_sweep(spec: Spec, out: str, *, workers=None, scheduler=None,
              progress=None, on_result=None, note=None):
    """Runs every run of ``spec`` not yet in ``out/runs.csv``; returns
    ``(skipped, report, rows)`` where ``rows`` are the table's rows of this
    spec at the end (:class:`~drake_adaptive.loop.rows.RunRow` as read
    back by :func:`table_row`, those run now as those of earlier
    sessions). The table is locked for the whole sweep
    (:class:`~drake_adaptive.engine.tables.AppendLock`: a second sweep on
    ``out`` raises ``TableError``) and read back checked
    (:func:`table_rows`). ``progress`` as :func:`~drake_adaptive.engine.
    batch.run_batch`'s, or a function of the count of runs left that
    returns one. ``note(text)`` hears of a repaired table. Raises
    ``BatchInterrupted``
    like :func:`~drake_adaptive.engine.batch.run_batch`, with every
    finished row already in the table."""
    from drake_adaptive.engine.batch import run_batch
    os.makedirs(out, exist_ok=True)
    table = os.path.join(out, TABLE)
    names = columns(spec)
    lock = AppendLock(table)
    try:
        lines = lock.read()
        if lock.repaired and note is not None:
            note(f"{table}: its last line was cut short ({lock.repaired} "
                 "bytes, a run stopped while writing it); removed, that run "
                 "runs again")
        rows = table_rows(lines, table, names)
        done = {r.run_id for r in rows}
        if not lines:
            lock.write(_csv_line(names))
        ids = [t.run_id for t in spec.tasks()]
        wanted = set(ids)
        remaining = sum(1 for i in ids if i not in done)
        todo = (t for t in spec.tasks() if t.run_id not in done)
        mine = [r for r in rows if r.run_id in wanted]

        def each(row):
            cells = row.as_dict(BATCH_COLUMNS)
            lock.write(_csv_line([_cell(cells.get(n)) for n in names]))
            mine.append(table_row({n: str(_cell(cells.get(n)))
                                   for n in names}))
            if on_result is not None:
                on_result(row)

        if callable(progress):
            progress = progress(remaining)
        try:
            report = run_batch(todo, workers=workers if remaining else 1,
                               scheduler=scheduler, progress=progress,
                               on_result=each, total=remaining,
                               keep_rows=False)
        except KeyboardInterrupt as e:
            e.rows = mine
            raise
    finally:
        lock.close()
    return spec.count() - remaining, report, mine


def read_table(path) -> list[RunRow]:
    """The table's rows (for reading results; a batch reads its table
    through :func:`run_sweep`'s lock and checks)."""
    with open(path, newline="", encoding="utf-8") as f:
        return [table_row(record) for record in csv.DictReader(f)]
