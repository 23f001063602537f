"""The batch engine (engine/batch.py, engine/tasks.py) and the ``random``
command on it: rows, errors, overrides, bounded start-up, arguments, and
Ctrl-C / SIGTERM."""

import os
import re
import signal
import time

import pytest

from drake_adaptive.cli import main
from drake_adaptive.engine.batch import (
    BatchError, random_tasks, run_batch)
from drake_adaptive.engine.tasks import (
    ERROR, MemoryWorld, RandomWorld, Task, apply_overrides, run_task)
from drake_adaptive.loop.rows import BATCH_COLUMNS, RunRow
from drake_adaptive.worlds.random_worlds import WorldOptions, random_world
from drake_adaptive.worlds.scenario import load_scenario

from cli_child import cli_child

SMALL = WorldOptions(size=4.0, max_obstacles=5, t_max=100.0)
SMALL_ARGS = ["--size", "4", "--max-obstacles", "5", "--t-max", "100"]
"""Seeds 10000..10005 of these: 4 reached, 2 timeouts (10001, 10002)."""


def test_overrides_set_dotted_fields_on_a_copy():
    scenario = random_world(3)
    changed = apply_overrides(scenario, [("planner.d_s", 0.3),
                                         ("sonar.rays_per_beam", 5),
                                         ("t_max", 10)])
    assert changed.planner.d_s == 0.3 and changed.sonar.rays_per_beam == 5
    assert changed.t_max == 10.0 and isinstance(changed.t_max, float)
    assert scenario == random_world(3)
    with pytest.raises(KeyError, match="planner.d_x: no such"):
        apply_overrides(scenario, [("planner.d_x", 1.0)])
    with pytest.raises(TypeError, match="sonar.rays_per_beam"):
        apply_overrides(scenario, [("sonar.rays_per_beam", 2.5)])


def test_a_run_that_raises_is_an_error_row_not_lost():
    class Exits(MemoryWorld):
        def scenario(self):
            raise SystemExit("a failed Drake check")

    good = Task(RandomWorld(10000, SMALL))
    rows = run_batch([good, Task(RandomWorld(10000, SMALL),
                                 {"planner.d_x": 1.0}),
                      Task(Exits(random_world(1))),
                      Task(RandomWorld(10000, SMALL), planner="nonesuch")],
                     workers=1).rows
    assert [r.outcome for r in rows] == ["reached", ERROR, ERROR, ERROR]
    assert "no such scenario field" in rows[1].reason
    assert rows[2].reason.startswith("SystemExit: a failed Drake check")
    assert "planner 'nonesuch'" in rows[3].reason
    assert rows[0].goal_miss < SMALL_GOAL_TOLERANCE


SMALL_GOAL_TOLERANCE = 0.1


def test_seed_and_overrides_reach_the_run():
    task = Task(RandomWorld(10000, SMALL), {"t_max": 5.0,
                                             "noise.range_sigma": 0.01},
                seed=77)
    row = run_task(task).as_dict(BATCH_COLUMNS)
    assert row["outcome"] == "timeout" and row["sim_time"] <= 5.0 + 1e-6
    assert row["seed"] == 77 and row["noise.range_sigma"] == 0.01
    assert task.run_id == Task(RandomWorld(10000, SMALL), {
        "t_max": 5.0, "noise.range_sigma": 0.01}, seed=77).run_id
    assert task.run_id != Task(RandomWorld(10000, SMALL), {
        "t_max": 5.0, "noise.range_sigma": 0.01}, seed=78).run_id


def test_local_cluster_gives_the_rows_of_one_process():
    tasks = list(random_tasks(10000, 4, options=SMALL)) + [
        Task(RandomWorld(10000, SMALL), {"planner.d_x": 1.0})]
    here = run_batch(tasks, workers=1)
    streamed = []
    there = run_batch(tasks, workers=2, on_result=streamed.append)
    assert there.workers == 2 and len(streamed) == 5
    by_id = {r.run_id: r for r in there.rows}
    assert len(by_id) == 5
    for row in here.rows:
        other = by_id[row.run_id]
        assert (other.outcome, other.sim_time, other.reason) == (
            row.outcome, row.sim_time, row.reason)
    assert there.counts == here.counts


def test_workers_that_do_not_start_end_the_batch_in_bounded_time(tmp_path):
    hang = tmp_path / "hang.py"
    hang.write_text("import time\ntime.sleep(600)\n")
    began = time.monotonic()
    with pytest.raises(BatchError, match="did not start within 3 s"):
        run_batch(list(random_tasks(0, 2)), workers=2, start_timeout=3.0,
                  cluster_options={"preload": [str(hang)]})
    assert time.monotonic() - began < 60.0


def test_random_argument_checks(tmp_path, capsys):
    # The noise seed takes 0..2**32-1: a bad argument, not an error world.
    assert main(["random", "-n", "2", "--noise",
                 "--seed", str(2**32 - 1)]) == 2
    assert "--seed 4294967295: with --noise" in capsys.readouterr().err
    assert main(["random", "--planner", "nonesuch"]) == 2
    # A billion seeds are not listed up front: the bad planner... and a
    # huge count with a bad folder fails at once, before any run.
    began = time.monotonic()
    (tmp_path / "file").write_text("")
    assert main(["random", "-n", "1000000000", "--save-failures",
                 str(tmp_path / "file")]) == 2
    assert time.monotonic() - began < 5.0


def test_random_caps_workers_and_runs_lazily(capsys):
    began = time.monotonic()
    status = main(["random", "-n", "1", "--seed", "10000", "--workers",
                   "1000", *SMALL_ARGS, "--quiet"])
    # One task: one worker, in this process, with a note; quickly.
    assert status == 0
    assert "1 workers" in capsys.readouterr().out
    assert main(["random", "-n", "1", "--seed", "10000", "--workers", "9",
                 *SMALL_ARGS]) == 0
    assert "note: --workers 9: starting 1" in capsys.readouterr().err
    assert time.monotonic() - began < 60.0
    tasks = random_tasks(0, 10**9)
    assert next(tasks).world.seed == 0 and next(tasks).world.seed == 1


def test_save_failures_never_replaces_a_file_unless_forced(tmp_path,
                                                           capsys):
    folder = tmp_path / "failures"
    args = ["random", "-n", "3", "--seed", "10000", "--workers", "1",
            *SMALL_ARGS, "--quiet", "--save-failures", str(folder)]
    assert main(args) == 1
    assert sorted(os.listdir(folder)) == ["random_10001.yaml",
                                          "random_10002.yaml"]
    text = (folder / "random_10001.yaml").read_text()
    assert "!Polygon" in text or "!Box" in text
    assert "\n- vertices:" not in text  # every obstacle tagged
    assert load_scenario(folder / "random_10001.yaml") == random_world(
        10001, SMALL)
    (folder / "random_10002.yaml").write_text("mine\n")
    capsys.readouterr()
    assert main(args) == 2
    assert "already holds random_10001.yaml and 1 more" in (
        capsys.readouterr().err)
    assert (folder / "random_10002.yaml").read_text() == "mine\n"
    assert main(args + ["--force"]) == 1
    assert load_scenario(folder / "random_10002.yaml") == random_world(
        10002, SMALL)


def _run_until_failures(args, failures, folder, sig, group):
    """Starts ``random`` in its own session, waits for ``failures`` failure
    lines, sends ``sig`` (to the whole group, as a terminal's Ctrl-C does,
    if ``group``), returns (status, stdout, stderr)."""
    err = []
    with cli_child(["random", *args, "--verbose", "--save-failures",
                    folder]) as proc:
        seen = 0
        while seen < failures:
            line = proc.stderr.readline()
            assert line, "random ended before the interrupt: " + "".join(err)
            err.append(line)
            seen += line.startswith("  seed ")
        if group:
            os.killpg(proc.pid, sig)
        else:
            proc.send_signal(sig)
        out, rest = proc.communicate(timeout=180)
    return proc.returncode, out, "".join(err) + rest


def _check_interrupted(status, out, err, folder, expected_status, name):
    assert status == expected_status, err
    assert "Traceback" not in err and "Traceback" not in out
    assert f"interrupted ({name}) after" in out
    head = re.search(r"after (\d+) of 500 runs", out)
    assert head and 0 < int(head.group(1)) < 500
    printed = set(re.findall(r"^  seed (\d+): ", err, re.MULTILINE))
    summarised = set(re.findall(r"^seed (\d+): ", out, re.MULTILINE))
    saved = {m.group(1) for m in (re.fullmatch(r"random_(\d+)\.yaml", n)
                                  for n in os.listdir(folder)) if m}
    assert len(printed) >= 2
    # Every failure printed before the interrupt is on disk, and is one the
    # summary lists.
    assert printed <= saved and saved == summarised
    for seed in saved:
        assert load_scenario(folder / f"random_{seed}.yaml") == random_world(
            int(seed), SMALL)


# Ctrl-C goes to the whole group, as a terminal sends it (and with two
# workers, so that the children see it too); SIGTERM to the command alone.
@pytest.mark.slow
@pytest.mark.parametrize(
    "workers, failures, sig, group, expected_status", [
        ("2", 3, signal.SIGINT, True, 130),
        ("1", 2, signal.SIGTERM, False, 143)],
    ids=["ctrl_c_exits_130", "sigterm_exits_143"])
def test_an_interrupt_keeps_failures_and_prints_the_summary(
        tmp_path, workers, failures, sig, group, expected_status):
    folder = tmp_path / "D"
    status, out, err = _run_until_failures(
        ["-n", "500", "--seed", "10000", "--workers", workers, *SMALL_ARGS],
        failures, folder, sig, group=group)
    _check_interrupted(status, out, err, folder, expected_status, sig.name)


def _quick_row(task):
    return RunRow(world=task.world.world_id, outcome="reached")


def test_an_interrupt_inside_a_rows_recording_waits_for_it_whole():
    """Deterministic (issue 19): Ctrl-C arrives in the middle of the
    recording of a row (after its save, before its progress line): the
    row is recorded whole, then the batch stops. Without ``_signals_held``
    the interrupt cuts the recording in two, every time."""
    from drake_adaptive.engine.batch import BatchInterrupted, run_batch
    tasks = [Task(RandomWorld(k), runner=_quick_row) for k in range(3)]
    steps = []

    def each(row):
        steps.append(("saved", row.world))
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.05)  # the handler runs here, at the latest
        steps.append(("printed", row.world))

    with pytest.raises(BatchInterrupted) as info:
        run_batch(tasks, workers=1, progress=False, on_result=each)
    assert steps == [("saved", "random_0"), ("printed", "random_0")]
    assert info.value.report.done == 1
    assert info.value.report.interrupted == "SIGINT"
