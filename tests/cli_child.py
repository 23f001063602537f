"""The command line as a child process, for the tests that signal it
mid-batch or run two at once (test_batch, test_sweep,
test_hostile_batches)."""

import contextlib
import os
import signal
import subprocess
import sys

CLI = [sys.executable, "-m", "drake_adaptive.cli"]


@contextlib.contextmanager
def cli_child(args, **popen):
    """``drake-adaptive ARGS`` started in its own session with text pipes
    (``popen`` goes to Popen); its whole group is killed if it still runs
    when the block ends, so that no test leaves a batch behind."""
    proc = subprocess.Popen(
        CLI + [str(a) for a in args], stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, start_new_session=True, **popen)
    try:
        yield proc
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def next_lines(proc, count, prefix):
    """The next ``count`` lines of the child's stderr, each required to
    start with ``prefix`` (e.g. a sweep's one line per finished run with
    ``--verbose``), past the ``[k/N] ...`` progress lines between them."""
    lines = []
    while len(lines) < count:
        line = proc.stderr.readline()
        assert line, lines
        if not line.startswith("["):
            lines.append(line)
    for line in lines:
        assert line.startswith(prefix), lines
    return lines
