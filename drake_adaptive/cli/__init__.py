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


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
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


if __name__ == "__main__":
    sys.exit(main())
