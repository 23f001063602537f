"""The ``drake-adaptive`` command line.

Each module here adds its own subcommands (``register(sub)``): ``runs``
(simulate, bench), ``batch`` (random), ``sweep`` (sweep), ``viz`` (plot, diagram, animate),
``barn`` (barn), ``compare`` (crossing, compare), ``planners``
(planners).
"""

import argparse
import os
import sys

from drake_adaptive.cli import (
    barn, batch, compare, planners, runs, sweep, viz)
from drake_adaptive.cli._common import (  # noqa: F401 -- re-exported
    BadInput, paper_scenario_paths)

COMMAND_MODULES = (runs, batch, sweep, viz, barn, compare, planners)


class _Parser(argparse.ArgumentParser):
    """argparse with a short complaint: one usage line and the error line
    (the full usage of a subcommand ran to five lines before the one that
    matters); ``-h`` still prints the whole usage."""

    def error(self, message):
        self.exit(2, f"usage: {self.prog} ... (see {self.prog} -h)\n"
                  f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="drake-adaptive",
        description="The Wai & Liu adaptive path planner as Drake systems.")
    sub = parser.add_subparsers(dest="command", required=True)
    for module in COMMAND_MODULES:
        module.register(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:  # argparse: --help (0) or a bad argument (2)
        return e.code if isinstance(e.code, int) else 2
    try:
        return args.func(args)
    except KeyboardInterrupt:
        # A batch prints its own summary; elsewhere Ctrl-C just stops.
        print("drake-adaptive: interrupted", file=sys.stderr)
        return 130
    except BadInput as e:
        # One line per problem (a scenario may have several).
        for line in str(e).splitlines() or [""]:
            print(f"drake-adaptive: error: {line}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        # The reader went away (`... --json | head -3`): stop quietly, as a
        # tool killed by SIGPIPE would. Point stdout at /dev/null so that
        # the interpreter's final flush cannot raise again.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141
    except OSError as e:
        # E.g. stdout or an output file on a full disk: one line, not a
        # traceback (exit 2, as for any input the command cannot use).
        where = e.filename or "output"
        try:
            print(f"drake-adaptive: error: {where}: "
                  f"{e.strerror or type(e).__name__}", file=sys.stderr)
        except OSError:
            pass
        return 2


if __name__ == "__main__":
    sys.exit(main())
