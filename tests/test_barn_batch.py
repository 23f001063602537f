"""``barn`` and ``crossing`` on the batch engine: the rows do not depend on
where the runs go (this process, a local cluster of two workers), and
Ctrl-C ends ``barn`` with the summary of what finished."""

import json
import os
import signal
import subprocess
import sys

import pytest

from drake_adaptive.cli import main

pytestmark = pytest.mark.slow  # BARN batches on worker processes

DATA = os.path.join(os.path.dirname(__file__), "data", "barn")
WORLDS = ["--worlds", "0,2,4"]


def rows_of(out):
    """The per-world JSON rows, less the wall time (the one column that
    may differ between two runs of the same world)."""
    lines = [json.loads(line) for line in out.strip().splitlines()]
    rows = [r for r in lines if "world" in r]
    for r in rows:
        r.pop("wall_time")
    return sorted(rows, key=lambda r: r["world"]), lines[-1]


def barn_rows(capsys, *options):
    code = main(["barn", DATA, *WORLDS, "--json", "--quiet", *options])
    rows, summary = rows_of(capsys.readouterr().out)
    return code, rows, summary


def test_one_worker_and_two_give_the_same_rows(capsys):
    one = barn_rows(capsys, "--workers", "1")
    two = barn_rows(capsys, "--workers", "2")
    assert [r["world"] for r in one[1]] == ["barn_0", "barn_2", "barn_4"]
    assert all(r["outcome"] != "error" for r in one[1]), one[1]
    assert two == one


def test_crossing_with_one_worker_and_two_gives_the_same_rows(capsys):
    def rows(*options):
        code = main(["crossing", "--robots", "2", "--rotations", "2",
                     "--json", "--quiet", *options])
        rows, table = rows_of(capsys.readouterr().out)
        return code, rows, table
    one = rows("--workers", "1")
    assert [r["world"] for r in one[1]] == [
        "crossing_2r_0of2/r0", "crossing_2r_0of2/r1",
        "crossing_2r_1of2/r0", "crossing_2r_1of2/r1"]
    assert rows("--workers", "2") == one


def test_sigint_prints_what_finished_and_exits_130():
    # The signal is sent as soon as the first world's row is out, while the
    # second world runs (each takes seconds).
    proc = subprocess.Popen(
        [sys.executable, "-m", "drake_adaptive.cli", "barn", DATA, *WORLDS,
         "--workers", "1", "--json", "--quiet"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        first = proc.stdout.readline()
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    rows, summary = rows_of(first + out)
    assert summary["interrupted"] == "SIGINT" and summary["asked"] == 3
    assert 1 <= summary["summary"]["runs"] == len(rows) < 3
