"""What every subcommand shares: how one is added, argument types, the
options several commands take, scenario loading, the bad-input exception
and progress lines."""

import argparse
import contextlib
import inspect
import math
import os
import sys
import time

from drake_adaptive.worlds.paper_scenarios import (  # noqa: F401
    PAPER_SCENARIO_NAMES, paper_scenario_paths)
from drake_adaptive.worlds.scenario import ScenarioError, load_scenario


MAX_INTEGER = 2 ** 53
"""Every integer on the command line (counts, indices, ranges' ends) is
within ±2⁵³, where a float still holds it exactly; checked as it is read,
before it becomes a float, a range's length or an index (10²⁰ in
``--worlds 0:10**20`` overflowed ``len(range)``)."""


def parse_integer(text: str) -> int:
    """``text`` as an integer within ±:data:`MAX_INTEGER`; ValueError
    otherwise (also for more digits than that can have)."""
    text = text.strip()
    if len(text.lstrip("+-")) > 16:
        raise ValueError(f"{text[:20]}...: more digits than an integer "
                         f"here may have (at most ±2^53)")
    value = int(text)
    if abs(value) > MAX_INTEGER:
        raise ValueError(f"{value}: beyond ±2^53")
    return value


def _number(kind, minimum, *, strict):
    """An argparse type: a finite number above (or from) ``minimum``."""
    def parse(text):
        try:
            value = (parse_integer if kind is int else kind)(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"expected a {'whole ' if kind is int else ''}number "
                f"within ±2^53, got {text[:40]!r}") from None
        if not math.isfinite(value) or (value <= minimum if strict
                                         else value < minimum):
            relation = ">" if strict else ">="
            raise argparse.ArgumentTypeError(
                f"expected a finite number {relation} {minimum:g}, got "
                f"{text}")
        return value
    return parse


POSITIVE = _number(float, 0.0, strict=True)
NON_NEGATIVE = _number(float, 0.0, strict=False)
COUNT = _number(int, 1, strict=False)
INDEX = _number(int, 0, strict=False)

MIN_REALTIME_RATE = 0.01
"""``--realtime-rate`` is at least a hundredth of real time: a 5 s run
then takes at most 500 s of the wall clock (at 1e-9 it took 158 years)."""


def REALTIME_RATE(text):
    """An argparse type: 0 (as fast as possible) or a rate of at least
    :data:`MIN_REALTIME_RATE`."""
    value = NON_NEGATIVE(text)
    if 0.0 < value < MIN_REALTIME_RATE:
        raise argparse.ArgumentTypeError(
            f"expected 0 (as fast as possible) or a rate >= "
            f"{MIN_REALTIME_RATE:g}, got {text}")
    return value


OPTIONS = {
    "--quiet": dict(action="store_true", help="no progress bar or lines"),
    "--verbose": dict(action="store_true", help="also a line per finished "
                      "run on stderr"),
    "--json": dict(action="store_true"),
    "--force": dict(action="store_true"),
    "--t-max": dict(type=POSITIVE, default=None,
                    help="override the scenario's t_max (s)"),
    "--start": dict(type=int, default=None),
    "--planner": dict(default="paper"),
    "--robots": dict(default="2:6"),
    "--rotations": dict(type=COUNT, default=3),
    "--out": dict(metavar="DIR", required=True),
    "--output": dict(required=True, metavar="FILE"),
    "--barn": dict(default=None, metavar="DIR"),
    "--barn-worlds": dict(default="0:300:2"),
    "--set": dict(action="append", default=[], metavar="FIELD=VALUE",
                  help="a scenario field, e.g. planner.d_s=0.12, "
                  "robot.v_max=1.0 or sonar.ring=ring16 (repeatable; "
                  "checked as the scenario file is)"),
}
"""The options several subcommands take, each with one type and default
(``--start`` is 1-based everywhere, ``--t-max`` always a positive time,
``--rotations`` the same count for ``crossing`` and ``compare``,
``--barn-worlds`` BARN's even half unless a command takes fewer). A command
adds its own help where the option means more there (what ``--json``
prints, what ``--force`` replaces)."""

_FLAGS = {"--output": ("-o", "--output")}
"""The short flags of shared options."""


def add_option(parser, name, **changes) -> None:
    """Adds the shared option ``name`` of :data:`OPTIONS` to ``parser``;
    ``changes`` (most often the command's own ``help``) override its
    settings."""
    parser.add_argument(*_FLAGS.get(name, (name,)),
                        **(OPTIONS[name] | changes))


def add_command(sub, name, func, *, help):
    """Adds the subcommand ``name``, run by ``func``, to ``sub`` (argparse's
    subparsers) and returns its parser. ``help`` is the command's line in
    ``drake-adaptive -h``; ``func``'s docstring, if it has one, is the
    description its own ``-h`` prints (rewrapped by argparse), so that the
    prose stands once, beside the code it describes."""
    parser = sub.add_parser(name, help=help,
                            description=inspect.getdoc(func))
    parser.set_defaults(func=func)
    return parser


class BadInput(Exception):
    """Input the command cannot use: exit status 2, one line on stderr."""


@contextlib.contextmanager
def bad_input(*errors):
    """Turns ``errors`` raised inside the block into :class:`BadInput`
    (their message, one line and exit status 2; no traceback)."""
    try:
        yield
    except errors as e:
        raise BadInput(str(e)) from None


def _load(path, settings=(), planner=None):
    """The scenario of ``path`` run by ``planner`` (``--planner``; None:
    the file's) with ``--set``'s ``settings`` applied, and checked again as
    a file is (``--set planner.d_s=-1``: one line, exit 2; a ring the
    planner cannot read, too)."""
    with bad_input(ScenarioError):
        scenario = load_scenario(path)
    if planner is not None:
        scenario.planner_kind = planner
    if not settings:
        return scenario
    from drake_adaptive.worlds.overrides import apply_overrides
    from drake_adaptive.worlds.validation import check_scenario
    with bad_input(ValueError):
        scenario = apply_overrides(scenario, settings)
    refuse_settings(settings, [str(p) for p in check_scenario(
        scenario, os.fspath(path))])
    return scenario


def refuse_settings(settings, problems) -> None:
    """:class:`BadInput` (one line, exit 2) with the first of
    ``problems``, what the scenario's checks refuse once ``--set``'s
    ``settings`` are applied, and how many more; nothing without."""
    if not problems:
        return
    more = f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""
    given = f"--set {' '.join(settings)}: " if settings else ""
    raise BadInput(f"{given}{problems[0]}{more}")


def _starts(scenario, start, path):
    """0-based start indices for ``--start K``. K is 1-based, as the S1,
    S2, ... of the figures, file names and table: ``--start 2`` is S2,
    Python's ``start_index`` 1."""
    if start is None:
        return list(range(len(scenario.starts)))
    n = len(scenario.starts)
    if not 1 <= start <= n:
        raise BadInput(f"{path}: --start {start}: the scenario has {n} "
                       f"start(s), S1..S{n} (--start 1..{n})")
    return [start - 1]


def _writable_folder(path, option):
    """Makes ``path`` (a folder) or says, as bad input, why it cannot."""
    try:
        os.makedirs(path, exist_ok=True)
    except OSError as e:
        raise BadInput(f"{option} {path}: {e.strerror}") from None
    if not os.access(path, os.W_OK):
        raise BadInput(f"{option} {path}: not writable")


def _progress(message):
    print(message, file=sys.stderr, flush=True)


def progress_of(args, total, what="run"):
    """The :class:`~drake_adaptive.engine.progress.Progress` of a command's
    ``total`` runs: a bar on a terminal, a plain line now and then
    elsewhere, nothing with ``--quiet``; per-run lines with
    ``--verbose``."""
    from drake_adaptive.engine.progress import Progress, mode_for
    return Progress(total, mode=mode_for(quiet=args.quiet),
                    verbose=getattr(args, "verbose", False), what=what)


def _simulate_jobs(jobs, t_max, shown, each=None, **options):
    """Simulates (scenario, start) jobs in order, ``shown`` (a
    :class:`~drake_adaptive.engine.progress.Progress`) updated as each ends
    and a line per run (off a terminal, or with ``--verbose``);
    ``each(result)`` is called as each run ends. ``options`` go to
    ``simulate`` (robot, simulator_config, meshcat)."""
    from drake_adaptive.loop.simulate import simulate
    from drake_adaptive.worlds.validation import tick_problem
    for scenario, _ in jobs:
        problem = tick_problem(scenario.t_max if t_max is None else t_max,
                               scenario.planner.dt)
        if problem:
            raise BadInput(f"{scenario.name}: t_max: {problem}")
    results = []
    try:
        for n, (scenario, k) in enumerate(jobs, 1):
            began = time.perf_counter()
            if options.get("robot") == "multibody":
                # A multibody run takes minutes: its simulated time shows.
                limit = scenario.t_max if t_max is None else t_max
                options["on_time"] = (
                    lambda t, name=f"{scenario.name} S{k + 1}", limit=limit:
                    shown.running(f"{name}: t = {t:.0f} of {limit:g} s"))
            try:
                results.append(simulate(scenario, k, t_max=t_max, **options))
            except ValueError as e:
                # A scenario the chosen robot cannot run (e.g. wheels other
                # than the shipped multibody model's): one line, exit 2.
                raise BadInput(f"{scenario.name}: {e}") from None
            if each is not None:
                each(results[-1])
            # One run can take minutes (the multibody robot): off a
            # terminal each one's line is the progress line.
            shown.update(results[-1].outcome, line=(
                f"[{n}/{len(jobs)}] {scenario.name} S{k + 1}: "
                f"{results[-1].outcome} "
                f"({time.perf_counter() - began:.1f} s)"))
    finally:
        shown.close()
    return results


def _simulate_starts(scenario, starts, t_max, shown):
    return _simulate_jobs([(scenario, k) for k in starts], t_max, shown)


def add_engine_options(parser) -> None:
    """``--workers`` and ``--scheduler``: where a batch command's runs go
    (engine/batch.py's engine), the same for every batch command."""
    parser.add_argument("--workers", type=COUNT, default=None,
                        help="local worker processes (default and most: one "
                        "per core; 1 runs in this process)")
    parser.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                        default=None,
                        help="run on an existing Dask cluster (dask "
                        "scheduler + dask worker; see docs/batches.md)")


def report_bad_input(rows, *, of: int = None) -> bool:
    """For a batch whose rows are written: prints one line naming the
    worlds whose runs were given bad input (an ``error`` row whose reason
    starts with ``BAD_INPUT``; ``rows`` are (world, outcome, reason)) and
    returns True, the batch's exit 2; False when there were none. ``of``:
    the batch's world count, said in the line."""
    from drake_adaptive.engine.tasks import BAD_INPUT
    first = {}
    for world, outcome, reason in rows:
        if outcome == "error" and reason.startswith(BAD_INPUT):
            first.setdefault(world, reason[len(BAD_INPUT):])
    if not first:
        return False
    bad = list(first)  # In the batch's order.
    names = ", ".join(bad[:10]) + (f" and {len(bad) - 10} more"
                                   if len(bad) > 10 else "")
    count = f"{len(bad)}" + (f" of {of}" if of is not None else "")
    print(f"drake-adaptive: error: bad input in {count} worlds: {names} "
          f"(first: {first[bad[0]][:300]})", file=sys.stderr)
    return True
