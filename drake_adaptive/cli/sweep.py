"""``sweep``: every combination of worlds, parameter values, planners and
seeds of a spec, one row per run in ``OUT/runs.csv``, resumable.

Exit status as ``random``: 0 when every run of the spec (those run now and
those already in the table) reached the object, 1 when any did not, 2 for
a bad spec or folder, 130 after Ctrl-C and 143 after SIGTERM (every
finished run is already in the table; a rerun does only the rest).
"""

import collections
import os
import sys

from drake_adaptive.cli._common import (
    BadInput, _writable_folder, add_command, add_engine_options,
    add_option, bad_input, progress_of, report_bad_input)
from drake_adaptive.cli.batch import INTERRUPT_STATUS, cap_workers


def cmd_sweep(args) -> int:
    """Runs every combination of the worlds, grid values, planners and seeds
    of SPEC.yaml (docs/batches.md) on local worker processes or a Dask
    cluster, appends one row per run to OUT/runs.csv as it finishes, skips
    the runs already there (resume), and writes summary figures in OUT. Exit
    status: 0 if every run reached the object, 1 if any did not, 2 for a bad
    spec, 130 after Ctrl-C, 143 after SIGTERM."""
    from drake_adaptive.engine.batch import BatchError, BatchInterrupted
    from drake_adaptive.engine.sweep import (
        TABLE, SweepSpecError, load_spec, run_label, run_sweep)
    from drake_adaptive.engine.tables import TableError, refuse_link
    from drake_adaptive.viz.sweep import figure_names
    with bad_input(SweepSpecError):
        spec = load_spec(args.spec)
    _writable_folder(args.out, "--out")
    table = os.path.join(args.out, TABLE)
    figures = [os.path.join(args.out, n) for n in figure_names(
        spec.parameters)]
    with bad_input(TableError):
        for path in figures:
            refuse_link(path, "figure")
    if not os.path.lexists(table) and not args.force:
        # A folder without this sweep's table: figures there are someone
        # else's, not to be replaced.
        clash = [p for p in figures if os.path.lexists(p)]
        if clash:
            raise BadInput(f"--out {args.out}: holds {os.path.basename(clash[0])}"
                           f" but no {TABLE}: not this sweep's; add --force "
                           "to replace it, or choose another folder")
    workers = cap_workers(args.workers, spec.count(), args.scheduler,
                          args.quiet)
    status = None
    # The bar counts the runs still to do (an earlier session's are read
    # back, not run): run_sweep says how many as it starts.
    shown = _Shown(args)
    seeded = any(seed is not None for seed in spec.seeds)
    try:
        skipped, report, mine = run_sweep(
            spec, args.out, workers=workers, scheduler=args.scheduler,
            progress=shown.of,
            on_result=lambda row: shown.progress.say(
                "  " + run_label(row, seeded=seeded) + f": {row.outcome}"),
            note=None if args.quiet else _note)
    except BatchInterrupted as e:
        skipped, report, mine = None, e.report, getattr(e, "rows", [])
        status = INTERRUPT_STATUS[e.signum]
    except (BatchError, SweepSpecError, TableError) as e:
        raise BadInput(str(e)) from None
    if shown.progress is not None:
        shown.progress.close()
    counts = collections.Counter(r.outcome for r in mine)
    from drake_adaptive.viz.sweep import write_sweep_figures
    written = write_sweep_figures(mine, spec.parameters, args.out)
    head = f"sweep {args.spec}: {len(mine)} of {spec.count()} runs in {table}"
    if skipped:
        head += f" ({skipped} from an earlier session)"
    if report.interrupted:
        # A line of its own: the head holds the user's paths, whole.
        head += (f"\ninterrupted ({report.interrupted}) after {report.done}"
                 " runs this session")
    print(head)
    print("  ".join(f"{o} {n}" for o, n in sorted(counts.items())))
    print("figures: " + " ".join(written))
    if status is not None:
        return status
    # Every row is in the table; a sweep given bad input says so (exit 2).
    if report_bad_input((r.world, r.outcome, r.reason) for r in mine):
        return 2
    return 0 if counts.get("reached", 0) == len(mine) else 1


def _note(text):
    print(f"note: {text}", file=sys.stderr, flush=True)


class _Shown:
    """The sweep's progress, made when run_sweep knows how many runs are
    left (``of(remaining)``)."""

    def __init__(self, args):
        self.args = args
        self.progress = None

    def of(self, remaining):
        self.progress = progress_of(self.args, remaining)
        return self.progress


def register(sub) -> None:
    """Adds this module's subcommands to ``sub``."""
    p = add_command(sub, "sweep", cmd_sweep,
                    help="run every combination of a parameter sweep spec")
    p.add_argument("spec", metavar="SPEC.yaml")
    add_option(p, "--out", help="folder of the table (runs.csv) and figures")
    add_engine_options(p)
    add_option(p, "--force", help="replace summary figures found in an "
               "--out that holds no runs.csv")
    add_option(p, "--quiet")
    add_option(p, "--verbose")
