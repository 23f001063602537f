"""``random --scheduler`` against a real cluster: a ``dask scheduler`` and a
``dask worker --nworkers 2 --nthreads 1`` started as separate processes on
127.0.0.1, as docs/batches.md tells a user to; the counts and failures must
be those of the same seeds in one process."""

import json
import os
import pathlib
import signal
import socket
import subprocess
import sys
import time

import pytest

from drake_adaptive.cli import main

pytestmark = pytest.mark.slow  # starts Dask schedulers and workers

BIN = pathlib.Path(sys.executable).parent
DASK = BIN / "dask"
CLI = [sys.executable, "-m", "drake_adaptive.cli"]
SEEDS = ["-n", "4", "--seed", "5000"]


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _start(args, log):
    return subprocess.Popen([str(DASK), *args], stdout=log,
                            stderr=subprocess.STDOUT,
                            start_new_session=True)


def _stop(proc):
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def _start_scheduler(port, log):
    """A ``dask scheduler`` on 127.0.0.1:``port``, returned once it takes
    connections; stopped again if it dies or does not within 60 s."""
    scheduler = _start(["scheduler", "--host", "127.0.0.1", "--port",
                        str(port), "--no-dashboard"], log)
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                socket.create_connection(("127.0.0.1", port), 1).close()
                return scheduler
            except OSError:
                assert scheduler.poll() is None, "dask scheduler died"
                assert time.monotonic() < deadline, "no scheduler in 60 s"
                time.sleep(0.2)
    except BaseException:
        _stop(scheduler)
        raise


@pytest.fixture
def cluster(tmp_path):
    if not DASK.exists():
        pytest.fail(f"{DASK}: no dask command (pip install dask[distributed])")
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    log = open(tmp_path / "cluster.log", "w")
    scheduler = worker = None
    try:
        scheduler = _start_scheduler(port, log)
        worker = _start(["worker", address, "--nworkers", "2", "--nthreads",
                         "1", "--no-dashboard", "--local-directory",
                         str(tmp_path / "work")], log)
        yield address
    finally:
        for proc in (worker, scheduler):
            if proc is not None:
                _stop(proc)
        log.close()


def test_random_on_a_cluster_gives_the_counts_of_one_process(cluster,
                                                             capsys):
    assert main(["random", *SEEDS, "--workers", "1", "--json",
                 "--quiet"]) in (0, 1)
    here = json.loads(capsys.readouterr().out)
    done = subprocess.run(
        CLI + ["random", *SEEDS, "--scheduler", cluster, "--json",
               "--quiet"], capture_output=True, text=True, timeout=600)
    assert done.returncode in (0, 1), done.stderr
    assert "Traceback" not in done.stderr
    there = json.loads(done.stdout)
    assert there["workers"] == 2
    assert there["counts"] == here["counts"]
    assert sum(here["counts"].values()) == 4

    def failures(report):
        return [(f["seed"], f["outcome"], f["reason"])
                for f in report["failures"]]
    assert failures(there) == failures(here)


BARN = os.path.join(os.path.dirname(__file__), "data", "barn")


def test_barn_on_a_cluster_gives_the_rows_of_one_process(cluster, capsys):
    def rows(out):
        lines = [json.loads(line) for line in out.strip().splitlines()]
        for r in lines[:-1]:
            r.pop("wall_time")
        return sorted(lines[:-1], key=lambda r: r["world"]), lines[-1]
    worlds = ["barn", BARN, "--worlds", "0,2,4", "--json", "--quiet"]
    assert main([*worlds, "--workers", "1"]) in (0, 1)
    here = rows(capsys.readouterr().out)
    done = subprocess.run(CLI + [*worlds, "--scheduler", cluster],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode in (0, 1), done.stderr
    assert "Traceback" not in done.stderr
    assert len(here[0]) == 3
    assert rows(done.stdout) == here


def test_a_cluster_without_workers_is_a_clear_error_in_bounded_time(
        tmp_path):
    from drake_adaptive.engine.batch import BatchError, random_tasks, run_batch
    port = _free_port()
    log = open(tmp_path / "scheduler.log", "w")
    scheduler = None
    try:
        scheduler = _start_scheduler(port, log)
        began = time.monotonic()
        with pytest.raises(BatchError, match="did not start within 2 s"):
            run_batch(random_tasks(0, 2), scheduler=f"tcp://127.0.0.1:{port}",
                      start_timeout=2.0)
        assert time.monotonic() - began < 30
    finally:
        if scheduler is not None:
            _stop(scheduler)
        log.close()
    free = _free_port()
    with pytest.raises(BatchError, match="cannot connect"):
        run_batch(random_tasks(0, 2), scheduler=f"tcp://127.0.0.1:{free}",
                  start_timeout=2.0)
