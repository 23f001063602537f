"""On a dask worker each run happens in a child process of that worker
(engine/_child.py): the simulating process has no other thread waking it,
and a run that kills its process is one ``error`` row, not a lost worker."""

import dataclasses
import os
import threading

from drake_adaptive.engine.batch import run_batch
from drake_adaptive.engine.tasks import Task
from drake_adaptive.loop.rows import RunRow


@dataclasses.dataclass(frozen=True)
class _Label:
    """A task's world that is only a name (its runner simulates nothing)."""

    label: str
    start = 0

    @property
    def world_id(self):
        return self.label

    def key(self):
        return f"label:{self.label}"


def _where(task):
    """Where the run happened, in its reason: ``pid=.. parent=..
    threads=..``."""
    return RunRow(world=task.world.label, outcome="reached",
                  reason=f"pid={os.getpid()} parent={os.getppid()} "
                  f"threads={threading.active_count()}")


def _crash(task):
    if task.world.label == "crash":
        os._exit(3)
    return _where(task)


def _tasks(runner, labels):
    return [Task(_Label(label), runner=runner) for label in labels]


def _seen(row) -> dict:
    return {k: int(v) for k, v in (
        item.split("=") for item in row.reason.split())}


def test_runs_happen_in_a_one_thread_child_of_the_worker():
    report = run_batch(_tasks(_where, "abcdef"), workers=2)
    rows = report.rows
    assert sorted(r.world for r in rows) == list("abcdef")
    seen = [_seen(r) for r in rows]
    # A dask worker process has its event loop and monitor threads; the
    # process that ran the task has only its main thread.
    assert {r["threads"] for r in seen} == {1}
    assert all(r["pid"] != os.getpid() for r in seen)
    # One long-lived child per worker, not a process per run.
    assert len({r["pid"] for r in seen}) <= 2
    assert len({r["parent"] for r in seen}) <= 2


def test_a_run_that_kills_its_process_is_an_error_row_and_the_next_runs():
    report = run_batch(_tasks(_crash, ["a", "crash", "b", "c"]), workers=2)
    by_label = {r.world: r for r in report.rows}
    assert by_label["crash"].outcome == "error"
    assert "died" in by_label["crash"].reason
    assert "exit status 3" in by_label["crash"].reason
    assert all(by_label[k].outcome == "reached" for k in "abc")
    assert report.counts == {"reached": 3, "error": 1}


def test_runs_go_several_to_a_dask_task_and_a_crash_costs_only_its_run():
    from drake_adaptive.engine.batch import _chunk_size
    labels = [f"r{k}" for k in range(64)]
    labels[21] = "crash"
    assert _chunk_size(len(labels), 2) == 2
    report = run_batch(_tasks(_crash, labels), workers=2)
    by_label = {r.world: r for r in report.rows}
    assert sorted(by_label) == sorted(labels)
    assert by_label["crash"].outcome == "error"
    assert "exit status 3" in by_label["crash"].reason
    assert report.counts == {"reached": 63, "error": 1}


def test_chunk_sizes_share_dask_costs_but_keep_tasks_for_balance():
    from drake_adaptive.engine.batch import MAX_CHUNK, _chunk_size
    assert _chunk_size(None, 2) == 1  # an iterator of unknown length
    assert _chunk_size(31, 2) == 1
    assert _chunk_size(200, 2) == 6
    assert _chunk_size(10**6, 2) == MAX_CHUNK
