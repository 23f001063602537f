"""Rows of earlier runs read back for ``compare`` (``--reuse``: an
earlier comparison.json; ``--barn-results``: an earlier ``barn --out``
JSON file), checked as hostile input.

Each file goes through :func:`~drake_adaptive.worlds.files.read_bounded`
(a regular file of at most :data:`MAX_ROWS_BYTES`: ``/dev/zero`` and a
FIFO are refused unread), is parsed with nesting bounded (a 100,000-deep
list is a message, not a ``RecursionError``), and every row is checked
column by column (:func:`~drake_adaptive.benchmarks.barn_out.row_problem`:
text, finite numbers or null, flags), so that a row whose outcome is a
list, a ``sim_time`` of text or 1e400 is one line naming the file, the
row and the column. Every problem raises :class:`ReuseError` (a
``ValueError``) with one line.
"""

import math
import re

from drake_adaptive.benchmarks.barn_out import MAX_VALUE, row_problem
from drake_adaptive.engine.tables import loads_bounded
from drake_adaptive.worlds.files import FileRefused, read_bounded

MAX_ROWS_BYTES = 32 * 1024 * 1024
"""An earlier comparison.json is at most 32 MiB (the full comparison of
docs/comparison/, 1000 random worlds and every planner, is 4.2 MB)."""

MAX_DEPTH = 32
"""Deepest nesting of JSON lists and objects (the files have 4)."""

_BARN_WORLD = re.compile(r"barn_(\d{1,9})")


class ReuseError(ValueError):
    """A file of earlier rows that cannot be used; one line."""


def _depth_ok(text: str) -> bool:
    """No bracket nesting deeper than :data:`MAX_DEPTH`, outside strings
    (checked before ``json.loads``, which recurses)."""
    depth, in_string, escaped = 0, False, False
    for ch in text:
        if in_string:
            if escaped:
                escaped = False
            elif ch == "\\":
                escaped = True
            elif ch == '"':
                in_string = False
        elif ch == '"':
            in_string = True
        elif ch in "[{":
            depth += 1
            if depth > MAX_DEPTH:
                return False
        elif ch in "]}":
            depth -= 1
    return True


def load_json(path, option: str, what: str):
    """The JSON value of the file at ``path``, read within the bounds."""
    try:
        data = read_bounded(path, MAX_ROWS_BYTES, what)
    except FileRefused as e:
        raise ReuseError(f"{option} {e}") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise ReuseError(f"{option} {path}: not {what} (not UTF-8 text)"
                         ) from None
    if not _depth_ok(text):
        raise ReuseError(f"{option} {path}: nested deeper than {MAX_DEPTH} "
                         "lists or objects; not " + what)
    try:
        return loads_bounded(text)
    except (ValueError, RecursionError) as e:
        raise ReuseError(f"{option} {path}: not {what} "
                         f"({' '.join(str(e).split())[:120]})") from None


def _checked_rows(rows, path, option, where):
    from drake_adaptive.loop.rows import BENCHMARK_COLUMNS, RunRow
    if not isinstance(rows, list):
        raise ReuseError(f"{option} {path}: {where}: expected a list of "
                         "rows")
    out = []
    for k, row in enumerate(rows):
        problem = _problem(row)
        if problem:
            raise ReuseError(f"{option} {path}: {where}[{k}]: {problem}")
        out.append(RunRow.from_dict(row, BENCHMARK_COLUMNS))
    return out


def _problem(row) -> str:
    problem = row_problem(row)
    if problem:
        return problem
    for key, value in row.items():
        # 1e400 parses as inf; an integer of 400 digits is no float.
        if isinstance(value, float) and not math.isfinite(value):
            return f"{key}: not a finite number"
        if isinstance(value, (int, float)) and not isinstance(value, bool) \
                and abs(value) > MAX_VALUE:
            return (f"{key}: {value:g} is beyond ±{MAX_VALUE:g} (no run's "
                    "time, length or clearance is)")
        if isinstance(value, int) and not isinstance(value, bool) and \
                abs(value) > 2 ** 63:
            return f"{key}: an integer out of range"
    return ""


def saved_comparison(path):
    """(rows, note) of an earlier ``compare`` run's comparison.json."""
    saved = load_json(path, "--reuse", "a compare comparison.json file")
    if not isinstance(saved, dict) or "rows" not in saved:
        raise ReuseError(f"--reuse {path}: not a compare comparison.json "
                         "file (expected an object with rows)")
    note = saved.get("note", "")
    if not isinstance(note, str):
        raise ReuseError(f"--reuse {path}: note: expected text")
    return _checked_rows(saved["rows"], path, "--reuse", "rows"), note


def reused_barn(paths, worlds):
    """The rows of earlier ``barn --out`` files, for the worlds asked."""
    rows = []
    for path in paths:
        saved = load_json(path, "--barn-results", "a barn --out JSON file")
        if not isinstance(saved, dict) or "runs" not in saved:
            raise ReuseError(f"--barn-results {path}: not a barn --out "
                             "JSON file (expected an object with runs)")
        given = saved.get("set") or []
        if not isinstance(given, list) or not all(
                isinstance(x, str) for x in given):
            raise ReuseError(f"--barn-results {path}: set: expected a list "
                             "of FIELD=VALUE")
        if given:
            raise ReuseError(f"--barn-results {path}: run with --set "
                             f"{' '.join(given)[:200]}, not the defaults")
        runs = _checked_rows(saved["runs"], path, "--barn-results", "runs")
        found = {}
        for k, run in enumerate(runs):
            match = _BARN_WORLD.fullmatch(run.world)
            if match is None:
                raise ReuseError(f"--barn-results {path}: runs[{k}]: world "
                                 f"{run.world[:40]!r} is not barn_K")
            index = int(match.group(1))
            if index in found:
                raise ReuseError(f"--barn-results {path}: runs[{k}]: "
                                 f"{run.world} given twice")
            found[index] = run
        missing = [k for k in worlds if k not in found]
        if missing:
            raise ReuseError(f"--barn-results {path}: lacks worlds "
                             f"{', '.join(map(str, missing[:10]))}")
        rows += [found[k] for k in worlds]
    return rows
