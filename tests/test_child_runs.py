"""On a dask worker each run happens in a child process of that worker
(engine/_child.py): the simulating process has no other thread waking it,
and a run that kills its process is one ``error`` row, not a lost worker."""

import os
import threading

from drake_adaptive.engine.batch import run_batch
from drake_adaptive.engine.tasks import CallTask


def _where(label):
    return {"outcome": "reached", "label": label, "pid": os.getpid(),
            "parent": os.getppid(), "threads": threading.active_count()}


def _crash(label):
    if label == "crash":
        os._exit(3)
    return _where(label)


def _failed(label, *, error):
    return {"outcome": "error", "label": label, "reason": str(error)}


def _tasks(function, labels):
    return [CallTask(function, (label,), f"child-{label}", _failed)
            for label in labels]


def test_runs_happen_in_a_one_thread_child_of_the_worker():
    report = run_batch(_tasks(_where, "abcdef"), workers=2)
    rows = report.rows
    assert sorted(r["label"] for r in rows) == list("abcdef")
    # A dask worker process has its event loop and monitor threads; the
    # process that ran the task has only its main thread.
    assert {r["threads"] for r in rows} == {1}
    assert all(r["pid"] != os.getpid() for r in rows)
    # One long-lived child per worker, not a process per run.
    assert len({r["pid"] for r in rows}) <= 2
    assert len({r["parent"] for r in rows}) <= 2


def test_a_run_that_kills_its_process_is_an_error_row_and_the_next_runs():
    report = run_batch(_tasks(_crash, ["a", "crash", "b", "c"]), workers=2)
    by_label = {r["label"]: r for r in report.rows}
    assert by_label["crash"]["outcome"] == "error"
    assert "died" in by_label["crash"]["reason"]
    assert "exit status 3" in by_label["crash"]["reason"]
    assert all(by_label[k]["outcome"] == "reached" for k in "abc")
    assert report.counts == {"reached": 3, "error": 1}


def test_runs_go_several_to_a_dask_task_and_a_crash_costs_only_its_run():
    from drake_adaptive.engine.batch import _chunk_size
    labels = [f"r{k}" for k in range(64)]
    labels[21] = "crash"
    assert _chunk_size(len(labels), 2) == 2
    report = run_batch(_tasks(_crash, labels), workers=2)
    by_label = {r["label"]: r for r in report.rows}
    assert sorted(by_label) == sorted(labels)
    assert by_label["crash"]["outcome"] == "error"
    assert "exit status 3" in by_label["crash"]["reason"]
    assert report.counts == {"reached": 63, "error": 1}


def test_chunk_sizes_share_dask_costs_but_keep_tasks_for_balance():
    from drake_adaptive.engine.batch import MAX_CHUNK, _chunk_size
    assert _chunk_size(None, 2) == 1  # an iterator of unknown length
    assert _chunk_size(31, 2) == 1
    assert _chunk_size(200, 2) == 6
    assert _chunk_size(10**6, 2) == MAX_CHUNK
