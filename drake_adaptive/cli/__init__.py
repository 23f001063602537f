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

    def _print_message(self, message, file=None):
        # argparse swallows an OSError here, so that ``--help >
        # /dev/full`` exited 0 with the help lost: raised, it is main's
        # one line and exit 2.
        if message:
            file = file or sys.stderr
            file.write(message)
            file.flush()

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


def _write_error(e) -> int:
    """One line for an ``OSError`` of an output (stdout or a file on a full
    disk, a link refused): exit 2, as for any input the command cannot
    use. stdout is then pointed at /dev/null, so that the interpreter's
    final flush of what it still holds cannot raise again."""
    try:
        print(f"drake-adaptive: error: {e.filename or 'output'}: "
              f"{e.strerror or type(e).__name__}", file=sys.stderr)
    except OSError:
        pass
    _detach_stdout()
    return 2


def _detach_stdout() -> None:
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())


def main(argv=None) -> int:
    parser = build_parser()
    try:
        try:
            args = parser.parse_args(argv)
        except SystemExit as e:  # argparse: --help (0) or a bad argument
            # Flushed here: a help text lost on a full disk is an error,
            # not exit 0.
            sys.stdout.flush()
            return e.code if isinstance(e.code, int) else 2
    except BrokenPipeError:
        _detach_stdout()
        return 141
    except OSError as e:
        return _write_error(e)
    try:
        code = args.func(args)
        # Flushed before the status is decided: a failed write to stdout
        # is the command's failure.
        sys.stdout.flush()
        return code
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
        # tool killed by SIGPIPE would.
        _detach_stdout()
        return 141
    except OSError as e:
        return _write_error(e)


if __name__ == "__main__":
    sys.exit(main())
