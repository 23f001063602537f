"""The batch engine: runs many :class:`~drake_adaptive.engine.tasks.Task` on
``dask.distributed`` and streams their rows
(:class:`~drake_adaptive.loop.rows.RunRow`) back as they finish.

- Without a scheduler, :func:`run_batch` starts a ``LocalCluster`` of
  ``workers`` processes of one thread each (Python threads do not speed a
  simulation: the GIL). ``workers=1`` runs in this process, without a
  cluster: the same rows, no start-up cost.
- With ``scheduler="tcp://HOST:PORT"`` it uses a cluster started with
  ``dask scheduler`` and ``dask worker`` (docs/batches.md); the project must
  be installed on every worker.
- On a worker, each run happens in a child process of that worker
  (:mod:`drake_adaptive.engine._child`): in the worker's own process the
  event loop's wake-ups cost a simulation about twice its CPU time.

Tasks are submitted lazily, in dask tasks of a few runs each
(:func:`_chunk_size`), a bounded number in flight (``2 x`` the workers'
threads), so an iterator of a billion tasks costs no memory up
front. A run that raises is recorded with outcome ``error``; a task that
kills its worker (dask gives up after a few tries) likewise. Workers that do
not start within ``start_timeout`` seconds, or a cluster that loses every
worker for that long, end the batch with :class:`BatchError` instead of a
wait forever.

Ctrl-C (SIGINT) or SIGTERM during :func:`run_batch` cancels what is in
flight, closes a cluster it started, and raises :class:`BatchInterrupted`
(a ``KeyboardInterrupt``) carrying the report of the runs that finished.
"""

import collections
import contextlib
import dataclasses
import itertools
import logging
import multiprocessing
import os
import re
import signal
import sys
import threading
import time
import typing

from drake_adaptive.engine._child import run_chunk_in_child
from drake_adaptive.loop.simulate import OUTCOMES
from drake_adaptive.engine.progress import Progress
from drake_adaptive.engine.tasks import ERROR, RandomWorld, Task, run_task
from drake_adaptive.loop.rows import RunRow
from drake_adaptive.worlds.random_worlds import WorldOptions

ALL_OUTCOMES = tuple(OUTCOMES) + (ERROR,)

START_TIMEOUT = 120.0
"""Seconds to wait for workers to start (a loaded machine needs tens)."""


class BatchError(RuntimeError):
    """The batch cannot run: no worker started, none is left, or a worker
    cannot import the project."""


class BatchInterrupted(KeyboardInterrupt):
    """Ctrl-C or SIGTERM during a batch; ``report`` holds what finished and
    ``signum`` the signal (``signal.SIGINT`` or ``signal.SIGTERM``)."""

    def __init__(self, report, signum):
        super().__init__(signal.Signals(signum).name)
        self.report = report
        self.signum = signum


class _Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread like Ctrl-C's KeyboardInterrupt."""


@dataclasses.dataclass
class BatchReport:
    """What a batch did. ``rows`` holds every task's row (a crossing's: its
    list of rows) if asked for (``keep_rows``), in the order they
    finished; ``failures`` always holds the rows that did not reach the
    object."""

    counts: collections.Counter = dataclasses.field(
        default_factory=collections.Counter)
    failures: list = dataclasses.field(default_factory=list)
    rows: typing.Optional[list] = None
    done: int = 0
    total: typing.Optional[int] = None
    workers: int = 0
    wall_time: float = 0.0
    interrupted: typing.Optional[str] = None
    """``"SIGINT"`` or ``"SIGTERM"`` if the batch was stopped early."""

    def outcome_counts(self) -> dict:
        """Every known outcome (and any other seen), zeros included."""
        known = list(ALL_OUTCOMES)
        known += sorted(set(self.counts) - set(known))
        return {o: self.counts.get(o, 0) for o in known}

    def record(self, row, keep):
        self.done += 1
        # A crossing's task gives a list of rows (one per robot), each
        # counted.
        for one in row if isinstance(row, list) else [row]:
            self.counts[one.outcome] += 1
            if one.outcome != "reached":
                self.failures.append(one)
        if keep:
            self.rows.append(row)


def _worker_setup():
    """On a worker: starts its first child process (engine/_child.py), and
    checks that the project imports (else a clear error now, not one
    ``error`` row per task)."""
    from drake_adaptive.engine._child import start_child
    start_child()
    import drake_adaptive.loop.simulate as loop_simulate
    # The package's folder: two levels above loop/simulate.py.
    return os.path.dirname(os.path.dirname(loop_simulate.__file__))


def _progress(progress, total) -> Progress:
    """``progress`` as a :class:`~drake_adaptive.engine.progress.Progress`:
    one given is used as it is; None is a bar on a terminal and nothing
    elsewhere, True a bar, False nothing."""
    if isinstance(progress, Progress):
        return progress
    if progress is None:
        progress = sys.stderr.isatty()
    return Progress(total, mode="bar" if progress else "off")


@contextlib.contextmanager
def _signals_as_interrupts():
    """SIGTERM raises like SIGINT in the main thread, for the duration."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        raise _Terminated()

    old = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


@contextlib.contextmanager
def _signals_held():
    """SIGINT and SIGTERM wait until the block ends: a row is recorded
    whole (counted, saved and printed) or not at all, never counted and
    saved by the interrupt's summary without its progress line. (Blocking
    the signals with ``pthread_sigmask`` would not do: dask's threads of
    this process take them, and Python runs the handler in this thread.)"""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught = []

    def hold(signum, frame):
        caught.append(signum)

    old = {s: signal.signal(s, hold) for s in (signal.SIGINT,
                                               signal.SIGTERM)}
    try:
        yield
    finally:
        for signum, handler in old.items():
            signal.signal(signum, handler)
        for signum in caught:
            handler = old[signum]
            if callable(handler):
                handler(signum, None)
            elif handler == signal.SIG_DFL:
                os.kill(os.getpid(), signum)


@contextlib.contextmanager
def _quiet_dask():
    """Dask logs at WARNING about closing workers and cancelled tasks at
    the end of an interrupted batch; those are expected, not news."""
    loggers = [logging.getLogger(n) for n in ("distributed", "tornado",
                                               "asyncio")]
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.CRITICAL)
    try:
        yield
    finally:
        for lg, level in zip(loggers, levels):
            lg.setLevel(level)


def run_batch(tasks: typing.Iterable[Task], *, workers: int = None,
              scheduler: str = None, progress: bool = None,
              on_result: typing.Callable[[RunRow], None] = None,
              total: int = None, keep_rows: bool = True,
              start_timeout: float = START_TIMEOUT,
              cluster_options: dict = None) -> BatchReport:
    """Runs ``tasks`` and returns the :class:`BatchReport`.

    ``workers``: processes of a local cluster (default: all cores, at most
    one per task when ``tasks`` has a length); 1 runs here, without a
    cluster. ``scheduler``: the address of an existing cluster (then
    ``workers`` is ignored). ``progress``: a
    :class:`~drake_adaptive.engine.progress.Progress` to update as each
    run ends, or True for a bar on stderr, False for none (default: a bar
    only when stderr is a terminal); it is closed when the batch ends. ``on_result(row)`` is called in this
    process as each run finishes, in finishing order. ``total``: the number
    of tasks, for the bar, when ``tasks`` is an iterator.
    ``cluster_options``: more keyword arguments for ``LocalCluster``.
    """
    if total is None and hasattr(tasks, "__len__"):
        total = len(tasks)
    if scheduler is None:
        workers = max(1, workers or os.cpu_count() or 1)
        if total is not None:
            workers = max(1, min(workers, total))
    report = BatchReport(rows=[] if keep_rows else None, total=total,
                         workers=workers or 0)
    shown = _progress(progress, total)

    def record(row):
        report.record(row, keep_rows)
        shown.update([one.outcome for one in (
            row if isinstance(row, list) else [row])])
        if on_result is not None:
            on_result(row)

    began = time.perf_counter()
    try:
        with _signals_as_interrupts():
            if scheduler is None and workers == 1:
                for task in tasks:
                    row = run_task(task)
                    with _signals_held():
                        record(row)
            else:
                _run_on_dask(iter(tasks), record, report, workers=workers,
                             scheduler=scheduler, start_timeout=start_timeout,
                             cluster_options=cluster_options or {})
    except KeyboardInterrupt as e:
        report.interrupted = ("SIGTERM" if isinstance(e, _Terminated)
                              else "SIGINT")
        report.wall_time = time.perf_counter() - began
        raise BatchInterrupted(report, signal.Signals[report.interrupted]
                               ) from None
    finally:
        shown.close()
    report.wall_time = time.perf_counter() - began
    return report


def _run_on_dask(tasks, record, report, *, workers, scheduler,
                 start_timeout, cluster_options):
    from distributed import Client, as_completed

    with contextlib.ExitStack() as stack:
        stack.enter_context(_quiet_dask())
        if scheduler is None:
            before = set(multiprocessing.active_children())
            # Each nanny hands the config of its creation to its worker.
            import dask
            stack.enter_context(dask.config.set(WORKER_CONFIG))
            cluster = _local_cluster(workers, cluster_options)
            stack.callback(_close_cluster, cluster, before)
            client = Client(cluster, set_as_default=False)
            stack.callback(_close, client)
            cluster.scale(workers)
            wanted = workers
        else:
            check_scheduler(scheduler)
            try:
                client = Client(scheduler, set_as_default=False,
                                timeout=CONNECT_TIMEOUT)
            except Exception as e:  # noqa: BLE001 -- any: no cluster.
                _abandon_clients(e)
                raise BatchError(f"--scheduler {scheduler}: cannot connect "
                                 f"within {CONNECT_TIMEOUT:g} s ("
                                 f"{type(e).__name__}: "
                                 f"{' '.join(str(e).split())[:200]})"
                                 ) from None
            stack.callback(_close, client)
            wanted = 1
        where = scheduler or "the local cluster"
        try:
            client.wait_for_workers(wanted, timeout=start_timeout)
        except TimeoutError:
            raise BatchError(
                f"{where}: {wanted} worker(s) did not start within "
                f"{start_timeout:g} s") from None
        _check_workers(client, where)
        report.workers = len(client.nthreads())
        in_flight = set()
        submitted = 0
        chunk_size = _chunk_size(report.total, report.workers)
        pending = as_completed(loop=client.loop)
        stack.callback(_cancel, client, in_flight)
        no_worker_since = None
        next_check = time.monotonic() + 2.0
        exhausted = False
        while True:
            # Keep every thread busy and one more task queued per thread.
            limit = 2 * max(1, sum(client.nthreads().values())
                            if time.monotonic() >= next_check
                            else report.workers)
            while not exhausted and len(in_flight) < limit:
                chunk = list(itertools.islice(tasks, chunk_size))
                if len(chunk) < chunk_size:
                    exhausted = True
                if not chunk:
                    break
                future = client.submit(run_chunk_in_child, chunk,
                                       pure=False,
                                       key=f"run-{chunk[0].run_id}-"
                                       f"{submitted}")
                submitted += len(chunk)
                future.tasks = chunk
                in_flight.add(future)
                pending.add(future)
            if not in_flight:
                break
            if pending.has_ready():
                for future in pending.next_batch(block=False):
                    in_flight.discard(future)
                    rows = _rows_of(future)
                    with _signals_held():
                        for row in rows:
                            record(row)
                continue
            time.sleep(0.05)
            if time.monotonic() >= next_check:
                next_check = time.monotonic() + 2.0
                threads = client.nthreads()
                report.workers = max(report.workers, len(threads))
                if threads:
                    no_worker_since = None
                elif no_worker_since is None:
                    no_worker_since = time.monotonic()
                elif time.monotonic() - no_worker_since > start_timeout:
                    raise BatchError(
                        f"{where}: no worker left for {start_timeout:g} s; "
                        f"{sum(len(f.tasks) for f in in_flight)} run(s) "
                        "unfinished")


def _abandon_clients(error) -> None:
    """Closes, here and quietly, the half-made ``Client`` a failed
    ``Client(...)`` left in ``error``'s traceback. Left alone, its
    ``__del__`` closed it at exit, timed out against a peer that is not a
    scheduler and printed "Exception ignored ... TimeoutError" after our
    one line."""
    import contextlib
    from distributed import Client
    frame = error.__traceback__
    while frame is not None:
        client = frame.tb_frame.f_locals.get("self")
        if isinstance(client, Client) and client.status != "closed":
            with contextlib.suppress(Exception):
                client.close(timeout=1)
            # Closed or not, nothing is left to close at exit.
            client.status = "closed"
            with contextlib.suppress(Exception):
                client._loop_runner.stop()
        frame = frame.tb_next


CONNECT_TIMEOUT = 5.0
"""Seconds to reach a ``--scheduler`` and read its handshake (a scheduler
on a private network answers in milliseconds)."""

_ADDRESS = re.compile(r"tcp://(\[[0-9a-fA-F:.]+\]|[A-Za-z0-9.\-]+):(\d{1,5})")


def check_scheduler(address: str, timeout: float = CONNECT_TIMEOUT) -> None:
    """Raises :class:`BatchError` (one line) unless ``address`` is
    ``tcp://HOST:PORT`` and a Dask scheduler answers there within
    ``timeout`` seconds. Dask's TCP comm has the listening side write its
    handshake (a msgpack mapping with ``pickle-protocol``) as soon as it
    accepts, before reading anything, so a peer that is not Dask (an HTTP
    server waits for a request) is told apart by reading: silence, or
    other bytes, within the timeout. Dask's scheduler has no
    authentication: run it on a private network (docs/batches.md)."""
    import socket
    where = f"--scheduler {address!r}"
    match = _ADDRESS.fullmatch(address or "")
    if match is None:
        raise BatchError(f"{where}: expected tcp://HOST:PORT (e.g. "
                         "tcp://10.0.0.5:8786)")
    host, port = match.group(1).strip("[]"), int(match.group(2))
    if not 0 < port < 65536:
        raise BatchError(f"{where}: port {port} is not in 1..65535")
    deadline = time.monotonic() + timeout
    try:
        sock = socket.create_connection((host, port), timeout=timeout)
    except OSError as e:
        raise BatchError(f"{where}: cannot connect within {timeout:g} s "
                         f"({e.strerror or type(e).__name__})") from None
    data = b""
    with sock:
        try:
            while len(data) < 4096 and b"pickle-protocol" not in data:
                left = deadline - time.monotonic()
                if left <= 0:
                    break
                sock.settimeout(left)
                chunk = sock.recv(4096)
                if not chunk:
                    break
                data += chunk
        except OSError:  # a timeout or a reset: no handshake either way
            pass
    if data is None or b"pickle-protocol" not in data:
        heard = ("nothing" if not data else f"{len(data)} bytes that are "
                 "not Dask's handshake")
        raise BatchError(f"{where}: not a Dask scheduler (heard {heard} "
                         f"within {timeout:g} s)")


MAX_CHUNK = 8
"""Runs per dask task at most. Dask's own work per task (client,
scheduler and worker messages) is a large part of a core beside short
runs one per task (docs/batches.md); a few runs per task share it."""


def _chunk_size(total, workers) -> int:
    """Runs per dask task: enough to share dask's cost per task, few enough
    that every worker gets ~16 tasks (the last ones balance the load)."""
    if not total:
        return 1
    return max(1, min(MAX_CHUNK, total // (16 * max(1, workers))))


def _rows_of(future) -> list:
    """The rows of a chunk's runs, in its order: a run whose child died is
    an ``error`` row, and so is every run of a task that failed outside
    :func:`run_task` (a worker killed by it, or one that cannot unpickle
    it)."""
    try:
        results = future.result()
    except Exception as e:  # noqa: BLE001 -- recorded as the run's reason.
        return [task.failed(e) for task in future.tasks]
    return [task.failed(result) if isinstance(result, BaseException)
            else result for task, result in zip(future.tasks, results)]


WORKER_CONFIG = {"distributed.worker.profile.enabled": False}
"""Dask settings of the local cluster's workers. The statistical profiler
(on by default) wakes every 10 ms in each worker and walks its threads'
stacks; on 2 cores that CPU is taken from the runs (docs/batches.md,
"Measurements behind the engine"). For a cluster of your own, set
``DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED=False`` (docs/batches.md)."""


def _local_cluster(workers, options):
    from distributed import LocalCluster
    kwargs = dict(n_workers=0, threads_per_worker=1, processes=True,
                  # No dashboard (none was asked for): the scheduler's
                  # HTTP routes on a free loopback port, so neither a
                  # "Port 8787 is already in use" warning nor a page on
                  # every interface.
                  dashboard_address="127.0.0.1:0",
                  scheduler_kwargs={"dashboard": False},
                  silence_logs=logging.CRITICAL,
                  # A Ctrl-C at the terminal reaches the workers too (one
                  # process group): they ignore it and the client stops
                  # them, so it ends with one summary, not a traceback each.
                  preload=["drake_adaptive.engine._worker_preload"])
    kwargs.update(options)
    return LocalCluster(**kwargs)


def _check_workers(client, where):
    try:
        client.run(_worker_setup)
    except Exception as e:  # noqa: BLE001 -- any failure means no batch.
        raise BatchError(f"{where}: a worker cannot import drake_adaptive "
                         f"(is the project installed on every worker?): "
                         f"{type(e).__name__}: {e}") from None


def _cancel(client, futures):
    if futures:
        with contextlib.suppress(Exception):
            client.cancel(list(futures), force=True)


def _close(thing):
    with contextlib.suppress(Exception):
        thing.close()


def _close_cluster(cluster, children_before):
    """Closes a local cluster, in bounded time: a worker stuck in start-up
    does not answer its nanny, so what is left after a grace period is
    killed (only the processes this cluster started)."""
    closer = threading.Thread(target=_close, args=(cluster,), daemon=True)
    closer.start()
    closer.join(timeout=5.0)
    for child in set(multiprocessing.active_children()) - children_before:
        with contextlib.suppress(Exception):
            child.kill()
            child.join(timeout=5.0)
    if closer.is_alive():
        # Else dask's exit hook tries (and fails, loudly) to close it again.
        from distributed.core import Status
        cluster.status = Status.closed


# --- random worlds (the ``random`` command's batch) -----------------------

def random_tasks(first_seed: int, count: int, *, options: WorldOptions = None,
                 with_noise: bool = False) -> typing.Iterator[Task]:
    """The tasks of seeds first_seed..first_seed+count-1, made one at a
    time (a billion seeds cost nothing until they are run)."""
    options = options or WorldOptions()
    return (Task(RandomWorld(seed, options, with_noise))
            for seed in itertools.islice(itertools.count(first_seed), count))


def run_worlds(seeds: typing.Sequence[int], *, options: WorldOptions = None,
               with_noise: bool = False, workers: int = None,
               scheduler: str = None) -> BatchReport:
    """Runs the random world of every seed (see :func:`run_batch` for
    ``workers`` and ``scheduler``); the report's rows in seed order."""
    options = options or WorldOptions()
    tasks = [Task(RandomWorld(int(seed), options, with_noise))
             for seed in seeds]
    report = run_batch(tasks, workers=workers, scheduler=scheduler,
                       progress=False)
    order = {task.world.world_id: k for k, task in enumerate(tasks)}
    report.rows.sort(key=lambda row: order[row.world])
    return report
