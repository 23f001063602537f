"""File names for figures derived from scenario names, made safe.

A scenario's ``name:`` is text from a file the user may not have written.
Used as a file name unchecked, ``name: "/home/me/victim"`` would replace
``/home/me/victim.png``, ``"../x"`` would write outside the folder, and two
scenarios both named ``w`` would share (and overwrite) one figure. So:

- :func:`safe_stem` keeps letters, digits, ``.``, ``_`` and ``-`` and turns
  anything else (separators included) into ``_``; no leading dot, so never
  ``..`` nor a hidden file;
- :func:`plan_figure_files` gives every scenario (every *object*, not every
  name) its own stem, numbered ``-2``, ``-3``, ... when stems collide, and
  checks that every path lies in the folder given;
- :func:`save_figure` creates the file exclusively unless told to replace
  it, so a file that appeared meanwhile is never overwritten either.

And for every output of every command (figures, the DOT text and its
rendering, replays), the one rule of writing: :func:`open_output` never
writes through a symbolic link (``O_NOFOLLOW``, also with ``--force``: a
link planted in an output folder would otherwise redirect the write
anywhere the user may write), and :func:`clashes` finds two outputs of one
command that name the same file (one would silently replace the other).
"""

import dataclasses
import errno
import os
import re

from drake_adaptive.viz.phases import start_label

_UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")
MAX_STEM = 80


def made_by(scenario, robot: str = "kinematic") -> list:
    """What made a scenario's runs, as its figures name it: the planner
    when not ``paper`` (the scenario's ``planner_kind``) and the robot kind
    when not ``kinematic``; [] for the paper's planner on the kinematic
    robot, whose figures keep the plain names."""
    kind = getattr(scenario, "planner_kind", "paper") or "paper"
    return ([kind] if kind != "paper" else []) + (
        [robot] if robot and robot != "kinematic" else [])


def made_by_text(scenario, robot: str = "kinematic") -> str:
    """``" (planner extended, multibody robot)"`` for a title; "" for the
    paper's planner on the kinematic robot."""
    kind = getattr(scenario, "planner_kind", "paper") or "paper"
    parts = ([f"planner {kind}"] if kind != "paper" else []) + (
        [f"{robot} robot"] if robot and robot != "kinematic" else [])
    return f" ({', '.join(parts)})" if parts else ""


def safe_stem(name: str) -> str:
    """A file-name stem for ``name``: no separators, no traversal, no
    hidden file, at most :data:`MAX_STEM` characters, never empty."""
    stem = _UNSAFE.sub("_", str(name)).lstrip("._-")[:MAX_STEM].rstrip(".")
    return stem or "scenario"


@dataclasses.dataclass
class FigureFiles:
    """The files written for one scenario's runs."""

    scenario: object
    starts: list
    """0-based start indices, in order."""
    figure: list
    """Path of the trajectory figure, one per format."""
    series: dict
    """start index -> paths of its time series, one per format."""

    @property
    def paths(self) -> list:
        return self.figure + [p for k in self.starts for p in self.series[k]]


def plan_figure_files(jobs, out_dir, *, formats=("png",),
                      robot: str = "kinematic") -> list[FigureFiles]:
    """The files :func:`~drake_adaptive.viz.figures.write_scenario_figures`
    writes for ``jobs`` (a list of (scenario, start_index)): per scenario
    ``<stem>.<fmt>`` and ``<stem>_s<K>_series.<fmt>`` (K = 1, 2, ... as the
    figures' S1, S2, ...), every name unique (compared without case, for
    case-insensitive file systems) and inside ``out_dir``. The stem is the
    scenario's name, then what made the runs (:func:`made_by`: the planner
    when not ``paper``, ``robot`` when not ``kinematic``), so that two
    planners' figures of one world never share a name, in one folder or
    across two runs of the command."""
    groups = {}
    for scenario, k in jobs:
        groups.setdefault(id(scenario), (scenario, []))[1].append(k)
    folder = os.path.abspath(out_dir)
    taken, plan = set(), []
    for scenario, starts in groups.values():
        starts = sorted(set(starts))
        base = safe_stem("_".join([scenario.name,
                                   *made_by(scenario, robot)]))
        for n in range(1, len(groups) + len(taken) + 2):
            stem = base if n == 1 else f"{base}-{n}"
            names = {k: [f"{stem}_{start_label(k).lower()}_series.{fmt}"
                         for fmt in formats] for k in starts}
            figure = [f"{stem}.{fmt}" for fmt in formats]
            every = figure + [x for v in names.values() for x in v]
            if not any(x.lower() in taken for x in every):
                break
        taken.update(x.lower() for x in every)
        entry = FigureFiles(
            scenario=scenario, starts=starts,
            figure=[os.path.join(folder, x) for x in figure],
            series={k: [os.path.join(folder, x) for x in v]
                    for k, v in names.items()})
        for path in entry.paths:
            # (safe_stem makes this hold; checked, not assumed)
            if os.path.dirname(path) != folder:
                raise ValueError(f"{path}: outside {folder}")
        plan.append(entry)
    return plan


def existing(paths) -> list:
    """The ones of ``paths`` that exist already (a dangling link counts)."""
    return [p for p in paths if os.path.lexists(p)]


def linked(paths) -> list:
    """The ones of ``paths`` that are symbolic links (dangling or not)."""
    return [p for p in paths if os.path.islink(p)]


def clashes(paths) -> list:
    """Pairs (a, b) of ``paths`` that name one file (the same folder once
    links in it are resolved, the same name without case, for
    case-insensitive file systems)."""
    seen, found = {}, []
    for path in paths:
        folder, name = os.path.split(os.path.abspath(path))
        key = (os.path.realpath(folder), name.lower())
        if key in seen:
            found.append((seen[key], path))
        else:
            seen[key] = path
    return found


def open_output(path, *, force: bool = True, text: bool = False):
    """``path`` opened for writing, never through a symbolic link (an
    ``OSError`` naming it; ``O_NOFOLLOW``); with ``force`` an existing
    file is replaced, without only a new file is made
    (``FileExistsError``)."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_NOFOLLOW | (
        os.O_TRUNC if force else os.O_EXCL)
    try:
        fd = os.open(path, flags, 0o666)
    except OSError as e:
        if e.errno == errno.ELOOP or os.path.islink(path):
            raise OSError(errno.ELOOP, "is a symbolic link; outputs are "
                          "not written through links", path) from None
        raise
    if text:
        return os.fdopen(fd, "w", encoding="utf-8")
    return os.fdopen(fd, "wb")


def save_figure(fig, path, *, force: bool = False, dpi: int = 130) -> str:
    """Saves ``fig`` to ``path`` (:func:`open_output`: never through a
    link; without ``force`` only as a new file)."""
    fmt = os.path.splitext(path)[1].lstrip(".").lower()
    with open_output(path, force=force) as f:
        fig.savefig(f, format=fmt, dpi=dpi)
    return path
