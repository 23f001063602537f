"""Runs a batch's tasks, on a dask worker, in a child process of that worker.

Why: a simulation is thousands of short Python callbacks from Drake's C++
per simulated second, and each one takes the GIL anew. In a dask worker
the event loop and the worker's monitors wake every few tens of
milliseconds in other threads of the same process and ask for the GIL;
the simulating thread then pays for every handover (the wake-ups, not
dask's work: a thread beside one that only sleeps 20 ms at a time pays
as much; a larger ``sys.setswitchinterval`` halves the loss at best;
measured in docs/batches.md, "Measurements behind the engine"). A child
process of the worker has no other thread: the
runs cost there what they cost in one process.

The child is a fresh interpreter (``python -m drake_adaptive.engine._child``,
not a fork of a process that has threads), started once per worker thread
and kept; a child that dies (a run that crashes the interpreter) makes
that run an ``error`` row and the next run starts a new child.
"""

import contextlib
import os
import subprocess
import sys
import threading

import cloudpickle

_lock = threading.Lock()
_idle = []
"""Children waiting for a run (one per worker thread at most)."""


class ChildDied(RuntimeError):
    """The child process running a task died (the task crashed it)."""


def _die_with_parent():
    """In the child: SIGKILL when the worker that started it ends, so a
    closed cluster leaves no simulation running (Linux; elsewhere the
    child ends when its pipe from the worker closes)."""
    if not sys.platform.startswith("linux"):
        return
    import ctypes
    import signal
    with contextlib.suppress(Exception):
        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        pr_set_pdeathsig = 1
        libc.prctl(pr_set_pdeathsig, signal.SIGKILL)


def _write(stream, obj):
    blob = cloudpickle.dumps(obj)
    stream.write(len(blob).to_bytes(8, "little") + blob)
    stream.flush()


def _read(stream):
    header = stream.read(8)
    if len(header) < 8:
        raise EOFError
    size = int.from_bytes(header, "little")
    blob = stream.read(size)
    if len(blob) < size:
        raise EOFError
    return cloudpickle.loads(blob)


class _Child:
    """One child process and its two pipes (multiprocessing cannot be
    used: dask's worker processes are daemonic, and those may not have
    multiprocessing children)."""

    def __init__(self):
        # PR_SET_PDEATHSIG follows the *thread* that started the child:
        # only the worker's main thread is sure to live as long as it.
        main = threading.current_thread() is threading.main_thread()
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(
            p for p in sys.path if p))
        self._process = subprocess.Popen(
            [sys.executable, "-m", "drake_adaptive.engine._child",
             "1" if main else "0"],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env)

    def call(self, task):
        try:
            _write(self._process.stdin, task)
            return _read(self._process.stdout)
        except (EOFError, OSError):
            self.close()
            code = self._process.returncode
            raise ChildDied(f"the run's process died (exit status {code})"
                            ) from None

    def close(self):
        with contextlib.suppress(Exception):
            self._process.kill()
        with contextlib.suppress(Exception):
            self._process.wait(timeout=5.0)


def _take():
    with _lock:
        if _idle:
            return _idle.pop()
    return _Child()


def _give_back(child):
    with _lock:
        _idle.append(child)


def start_child():
    """Starts one child now, without waiting for it to import the project
    (called in the worker's main thread when a batch starts, so that the
    child's imports overlap the worker's own)."""
    with _lock:
        if _idle:
            return
    _give_back(_Child())


def run_in_child(task):
    """:func:`~drake_adaptive.engine.tasks.run_task` of ``task``, run in a
    child process of this worker; raises :class:`ChildDied` if it died
    (and the next run starts a new one)."""
    child = _take()
    row = child.call(task)
    _give_back(child)
    return row


def run_chunk_in_child(tasks):
    """:func:`run_in_child` of each of ``tasks`` in turn: the list of their
    rows, with the :class:`ChildDied` error in place of the row of a run
    that killed its child (the next run gets a new child)."""
    rows = []
    for task in tasks:
        try:
            rows.append(run_in_child(task))
        except ChildDied as e:
            rows.append(e)
    return rows


def _serve():
    """The child's loop: a task in on stdin, its row out on stdout, until
    stdin closes. Anything the runs print goes to stderr, not into the
    pipe."""
    if sys.argv[1:2] == ["1"]:
        _die_with_parent()
    out = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)
    sys.stdout = sys.stderr
    inp = os.fdopen(os.dup(0), "rb")
    from drake_adaptive.engine.tasks import run_task
    while True:
        try:
            task = _read(inp)
        except EOFError:
            return
        _write(out, run_task(task))


if __name__ == "__main__":
    _serve()
