"""``barn --out DIR``'s rows, written as each world finishes and read back
to resume, like a sweep's table.

``DIR/barn_<planner>.rows.jsonl``: a first line naming the batch (planner,
``--set``, body radius), then one JSON line per finished world: its row
(:class:`~drake_adaptive.loop.rows.RunRow` in its ``BENCHMARK_COLUMNS``
view), its thinned
path and the SHA-256 of its world file. A rerun with the same settings
runs only the worlds not there (or whose file changed since); one of
other settings is refused. The file is locked for the whole batch
(:class:`~drake_adaptive.engine.tables.AppendLock`): a second ``barn`` on
the same ``--out`` and planner is refused. A damaged line is refused with
its number; a last line cut short (the batch killed while writing it) is
removed and its world run again.
"""

import json
import math
import os

from drake_adaptive.loop.rows import BENCHMARK_COLUMNS, RunRow
from drake_adaptive.engine.tables import (
    AppendLock, TableError, loads_bounded)

FORMAT = "drake-adaptive barn rows 1"

MAX_VALUE = 1e9
"""Largest magnitude of a number in a stored row: 1.7e308 times, summed
for a mean, overflowed to inf and broke the figures' axes; a run's time is
at most t_max (1e6 ticks), its lengths and clearances within the 1e7 m of
a world."""


def rows_path(folder, planner) -> str:
    return os.path.join(folder, f"barn_{planner}.rows.jsonl")


def _header(planner, overrides, body_radius) -> dict:
    return {"format": FORMAT, "planner": planner, "set": list(overrides),
            "body_radius": body_radius}


def _run_of(entry, path, number) -> RunRow:
    """The run of one stored line, checked (types of every column)."""
    where = f"{path}: line {number}"
    if not (isinstance(entry, dict) and isinstance(entry.get("row"), dict)
            and isinstance(entry.get("path"), list)
            and isinstance(entry.get("world_hash"), str)):
        raise TableError(f"{where}: expected {{row, path, world_hash}}; "
                         "the file is left as it was: fix or delete that "
                         "line")
    problem = row_problem(entry["row"])
    if problem:
        raise TableError(f"{where}: {problem}; the file is left as it was:"
                         " fix or delete that line")
    points = entry["path"]
    if not all(isinstance(p, list) and len(p) == 2 and all(
            _number(x) for x in p) for p in points):
        raise TableError(f"{where}: path: expected [u, v] pairs")
    return RunRow.from_dict(entry["row"], BENCHMARK_COLUMNS, path=points)


def _number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and \
        math.isfinite(x)


_TEXT = ("suite", "world", "planner", "outcome", "reason")
_NUMBERS = ("sim_time", "path_length", "reference_length",
            "shortest_length", "min_clearance", "wall_time", "path_ratio",
            "shortest_ratio", "barn_time", "v_max", "mean_dv")
_FLAGS = ("reachable", "reachability_certain", "barn_success")


def row_problem(row) -> str:
    """Why ``row`` (a stored benchmark row) is not one, or ``""``:
    text columns are text, numbers finite numbers or null, flags
    true/false/null. Columns this version does not know are ignored
    (another version may add some)."""
    if not isinstance(row, dict):
        return "a row is a mapping"
    for key in _TEXT[:4]:
        if not isinstance(row.get(key), str):
            return f"{key}: expected text, got {_shown(row.get(key))}"
    if not isinstance(row.get("reason", ""), str):
        return f"reason: expected text, got {_shown(row.get('reason'))}"
    for key in _NUMBERS:
        value = row.get(key)
        if value is not None and not _number(value):
            return f"{key}: expected a finite number or null, got " \
                f"{_shown(value)}"
        if value is not None and abs(value) > MAX_VALUE:
            return (f"{key}: {value:g} is beyond ±{MAX_VALUE:g} (no run's "
                    "time, length or clearance is)")
    for key in _FLAGS:
        if row.get(key) not in (None, True, False):
            return f"{key}: expected true, false or null, got " \
                f"{_shown(row.get(key))}"
    return ""


def _shown(value) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


class BarnRows:
    """The rows file of one ``barn --out`` batch, locked while open."""

    def __init__(self, folder, planner, overrides, body_radius):
        self.path = rows_path(folder, planner)
        self.lock = AppendLock(self.path)
        try:
            self.finished = self._read(_header(planner, overrides,
                                               body_radius))
        except BaseException:
            self.lock.close()
            raise

    def _read(self, header) -> dict:
        """{world name: (world hash, run)} of the lines already there."""
        lines = self.lock.read()
        if not lines:
            self.lock.write(json.dumps(header) + "\n")
            return {}
        try:
            first = loads_bounded(lines[0][1])
        except (ValueError, RecursionError):
            first = None
        if first != header:
            raise TableError(
                f"{self.path}: written by a barn run of other settings "
                f"({lines[0][1][:120]}); use another --out, or delete the "
                "file to start again")
        finished = {}
        for number, text in lines[1:]:
            try:
                entry = loads_bounded(text)
            except (ValueError, RecursionError) as e:
                raise TableError(f"{self.path}: line {number}: not JSON "
                                 f"({e}); the file is left as it was: fix "
                                 "or delete that line") from None
            run = _run_of(entry, self.path, number)
            if run.world in finished:
                raise TableError(
                    f"{self.path}: line {number}: {run.world} is also on "
                    f"line {finished[run.world][2]}; the file is left as it "
                    "was: delete one of them")
            finished[run.world] = (entry["world_hash"], run, number)
        return {w: (h, r) for w, (h, r, _) in finished.items()}

    def repaired(self) -> int:
        return self.lock.repaired

    def write(self, run: RunRow, world_hash: str) -> None:
        self.lock.write(json.dumps({"row": run.as_dict(BENCHMARK_COLUMNS),
                                    "path": run.path,
                                    "world_hash": world_hash},
                                   allow_nan=False) + "\n")

    def close(self) -> None:
        self.lock.close()
