"""A world's reachability for a body, computed once and kept.

Whether the goal is reachable, whether that is certain, and the grid's
shortest way (:mod:`~drake_adaptive.worlds.reachability`) depend on the
world's obstacles, start and goal and on the judge's criteria (the body
radius and the judge's goal tolerance) only, never on the planner; on
BARN they cost about as much as a short run (``docs/benchmarks.md``). So
a batch computes each once, and ``barn --out DIR`` keeps them in
``DIR/reachability.json`` for the next batch.

Key: the SHA-256 of the world file's bytes (an edited file is a new
world), the body radius as the run would use it (after ``--set``) and the
judge's goal tolerance (the suites' criteria: no ``--set planner.…`` moves
it). Choice: the reference path file is not in the key (it
does not change reachability). An entry is three values; a cache file
that is damaged, too large or of another shape is refused with one line,
never half read.
"""

import hashlib
import json
import math
import os

from drake_adaptive.engine.tables import (
    TableError, loads_bounded, refuse_link)
from drake_adaptive.worlds.files import FileRefused, read_bounded

CACHE_NAME = "reachability.json"
MAX_CACHE_BYTES = 16 * 1024 * 1024
"""A cache of 100,000 entries is about 12 MB."""


def reach_of(scenario, known, check: bool = True):
    """The ``(reachable, certain, shortest_length)`` of ``scenario``'s
    first start: ``known`` (a dict of those three, from the cache) when
    given, else computed; None when ``check`` is off."""
    if not check:
        return None
    if known is not None:
        return Known(**known)
    from drake_adaptive.worlds.reachability import reachability
    answer = reachability(scenario)
    return Known(reachable=answer.reachable, certain=answer.certain,
                 shortest_length=answer.path_length)


class Known:
    """A reachability answer in the shape runs read
    (:class:`~drake_adaptive.worlds.reachability.Reachability`'s
    ``reachable``, ``certain`` and ``path_length``)."""

    def __init__(self, reachable, certain, shortest_length):
        self.reachable = bool(reachable)
        self.certain = bool(certain)
        self.path_length = (math.nan if shortest_length is None
                            else float(shortest_length))


def file_hash(path) -> str:
    """SHA-256 (hex, 16 digits) of the file at ``path``; "" if unreadable."""
    from drake_adaptive.worlds.gazebo import MAX_WORLD_BYTES
    try:
        data = read_bounded(path, MAX_WORLD_BYTES, "a world file")
    except FileRefused:
        return ""
    return hashlib.sha256(data).hexdigest()[:16]


def barn_key(folder, index, body_radius, overrides, digest=None) -> str:
    """The cache key of BARN world ``index`` for this body and ``--set``
    (``digest``: the world file's :func:`file_hash`, if known); "" when
    the world cannot be read (it is not cached)."""
    from drake_adaptive.worlds.overrides import apply_overrides
    from drake_adaptive.worlds.barn import world_path
    from drake_adaptive.worlds.scenario import Scenario
    if digest is None:
        digest = file_hash(world_path(folder, index))
    if not digest:
        return ""
    from drake_adaptive.benchmarks.suites import suite_criteria
    probe = Scenario()
    if body_radius is not None:
        probe.robot.body_radius = float(body_radius)
    criteria = suite_criteria(apply_overrides(probe, overrides))
    return (f"{digest}:r={criteria.body_radius!r}:"
            f"tol={criteria.goal_tolerance!r}")


class ReachCache:
    """The entries of ``DIR/reachability.json`` (none if absent)."""

    def __init__(self, folder):
        self.path = os.path.join(folder, CACHE_NAME)
        self.entries = {}
        self.added = 0
        refuse_link(self.path, "cache")
        if not os.path.lexists(self.path):
            return
        try:
            data = loads_bounded(read_bounded(
                self.path, MAX_CACHE_BYTES, "a reachability cache"))
        except FileRefused as e:
            raise TableError(str(e)) from None
        except (ValueError, RecursionError) as e:
            raise TableError(f"{self.path}: not JSON ({e}); delete it to "
                             "compute reachability again") from None
        if not (isinstance(data, dict) and isinstance(data.get("entries"),
                                                      dict)):
            raise TableError(f"{self.path}: not a reachability cache "
                             "(expected {\"entries\": {...}})")
        for key, entry in data["entries"].items():
            if not _valid(entry):
                raise TableError(f"{self.path}: entry {key[:40]!r}: "
                                 "expected reachable, certain (true/false) "
                                 "and shortest_length (a number or null)")
            self.entries[key] = entry

    def get(self, key):
        return self.entries.get(key) if key else None

    def add(self, key, run) -> None:
        """Keeps the reachability of a finished ``run`` (a RunRow)
        under ``key``, unless unknown or the run did not decide it."""
        if not key or key in self.entries or run.reachable is None or \
                run.reachability_certain is None:
            return
        length = run.shortest_length
        self.entries[key] = {
            "reachable": bool(run.reachable),
            "certain": bool(run.reachability_certain),
            "shortest_length": (None if length is None or not
                                math.isfinite(length) else float(length))}
        self.added += 1

    def save(self) -> None:
        """Writes the entries (aside, then renamed) if any were added."""
        if not self.added:
            return
        refuse_link(self.path, "cache")
        temp = f"{self.path}.{os.getpid()}.tmp"
        with open(temp, "w") as f:
            json.dump({"entries": self.entries}, f, sort_keys=True)
        os.replace(temp, self.path)
        self.added = 0


def _valid(entry) -> bool:
    if not (isinstance(entry, dict) and set(entry) == {
            "reachable", "certain", "shortest_length"}):
        return False
    length = entry["shortest_length"]
    return (isinstance(entry["reachable"], bool)
            and isinstance(entry["certain"], bool)
            and (length is None or (isinstance(length, (int, float))
                                    and not isinstance(length, bool)
                                    and math.isfinite(length)
                                    and length >= 0)))
