"""The one run row (loop/rows.py): its three views keep the columns and
values the commands have always written, each reads back, and a sweep
table written by the version before the row type resumes as it was."""

import json
import math

import pytest

from drake_adaptive.cli import main
from drake_adaptive.engine.tables import TableError
from drake_adaptive.engine.tasks import BarnWorld, RandomWorld, Task
from drake_adaptive.loop.rows import (
    BATCH_COLUMNS, BENCHMARK_COLUMNS, SIMULATE_COLUMNS, RunRow)
from drake_adaptive.worlds.random_worlds import WorldOptions

SIMULATE_KEYS = [
    "scenario", "start_index", "start", "goal", "outcome", "reason",
    "sim_time", "ticks", "path_length", "min_clearance", "goal_miss",
    "wall_time", "end_pose", "barn_time", "barn_success", "mean_dv"]
"""``simulate --json``'s keys, in order, as SimulationResult.summary()
wrote them before the row type."""


def _run(**changes):
    values = dict(
        scenario="s", world="random_7", start_index=1, planner="paper",
        run_id="abc", overrides=(("planner.d_s", 0.15), ("t_max", 100.0)),
        start_pose=(0.1234567891, 1.0, 0.0), goal=(3.0, 4.0),
        outcome="reached", reason="at the goal",
        sim_time=101.10000000000001, ticks=1011, path_length=4.0000004,
        min_clearance=math.inf, goal_miss=0.0123456789123,
        wall_time=0.25, end_pose=(2.99999999, 4.0, 1.0), barn_time=None,
        barn_success=False, mean_dv=math.nan)
    values.update(changes)
    return RunRow(**values)


def test_the_simulate_view_keeps_its_keys_and_rounding():
    cells = _run().as_dict(SIMULATE_COLUMNS)
    assert list(cells) == SIMULATE_KEYS
    assert cells["start"] == [0.1234567891, 1.0, 0.0]  # as logged
    assert cells["end_pose"] == [3.0, 4.0, 1.0]         # 6 places
    assert cells["sim_time"] == 101.1 and cells["ticks"] == 1011
    # JSON has no infinity and no nan: nothing near, no wheel step.
    assert cells["min_clearance"] is None and cells["mean_dv"] is None
    json.dumps(cells, allow_nan=False)
    robot = _run(robot="r0").as_dict(SIMULATE_COLUMNS)
    assert list(robot) == SIMULATE_KEYS + ["robot"] and robot["robot"] == "r0"


def test_the_batch_view_is_exact_and_reads_back_from_its_cells():
    row = _run(seed=None)
    cells = row.as_dict(BATCH_COLUMNS)
    assert list(cells) == [
        "run_id", "world", "start", "planner", "seed", "planner.d_s",
        "t_max", "outcome", "goal_miss", "sim_time", "path_length",
        "min_clearance", "mean_dv", "wall_time", "reason"]
    assert cells["sim_time"] == 101.10000000000001  # not rounded
    assert cells["start"] == 1 and cells["seed"] is None
    text = {k: "" if v is None else str(v) for k, v in cells.items()}
    back = RunRow.from_dict(text, BATCH_COLUMNS, text=True)
    assert (back.sim_time, back.goal_miss, back.path_length) == (
        row.sim_time, row.goal_miss, row.path_length)
    assert back.min_clearance == math.inf and math.isnan(back.mean_dv)
    assert back.seed is None and back.start_index == 1
    # A swept value stays as its cell reads (the figures group by it).
    assert back.overrides == (("planner.d_s", "0.15"), ("t_max", "100.0"))
    with pytest.raises(ValueError, match="sim_time: expected a number"):
        RunRow.from_dict(dict(text, sim_time="soon"), BATCH_COLUMNS,
                         text=True)


def test_the_benchmark_view_derives_ratios_and_reads_back():
    row = _run(suite="barn", reference_length=2.0, shortest_length=None,
               reachable=True, reachability_certain=False, barn_time=50.0,
               barn_success=True, v_max=0.4, path=((0.0, 0.0), (1.0, 1.0)))
    cells = row.as_dict(BENCHMARK_COLUMNS)
    assert cells["path_ratio"] == 2.0 and cells["shortest_ratio"] is None
    assert cells["shortest_length"] is None and cells["min_clearance"] is None
    # T_opt = 2 m / 0.4 m/s = 5 s; 50 s is past 8 T_opt: 5 / 40.
    assert cells["barn_score"] == pytest.approx(0.125)
    back = RunRow.from_dict(json.loads(json.dumps(cells)), BENCHMARK_COLUMNS,
                            path=[[0.0, 0.0], [1.0, 1.0]])
    assert back.as_dict(BENCHMARK_COLUMNS) == cells
    assert back.path == row.path and back.reachability_certain is False


SMALL = WorldOptions(size=4.0, max_obstacles=5, t_max=100.0)


def test_run_ids_are_those_of_the_version_before():
    # Computed with the engine before the row type (commit 74fae09): a
    # sweep resumes on these ids, so a table written then is not run again.
    assert Task(RandomWorld(10000, SMALL), {
        "t_max": 5.0, "noise.range_sigma": 0.01}, seed=77).run_id == \
        "32878bc6923eec60"
    barn = BarnWorld("/data/BARN", 4, None, digest="abc")
    assert Task(barn, (("planner.d_s", 0.15),), "bug2").run_id == \
        "30f8b02706c2f4f3"
    # A benchmark's run of the same world is another run.
    assert Task(barn, (("planner.d_s", 0.15),), "bug2",
                suite="barn").run_id != "30f8b02706c2f4f3"


OLD_TABLE = """\
run_id,world,start,planner,seed,planner.d_s,outcome,goal_miss,sim_time,\
path_length,min_clearance,mean_dv,wall_time,reason
3983e50e78444d5d,random_10000,0,paper,0,0.15,timeout,2.130436742160683,5.0,\
0.19910003904607934,0.5591402098314777,0.008323305594183037,\
0.695288992001224,t_max = 5 s passed
e87a08c9103a605c,random_10000,0,paper,0,0.25,timeout,2.1308704017001503,5.0,\
0.19862821586768695,0.5614540504122967,0.016346359926853606,\
0.05013192500155128,t_max = 5 s passed
"""
"""runs.csv of OLD_SPEC as ``sweep`` wrote it before the row type."""

OLD_SPEC = """\
worlds:
  random: {seeds: [10000], size: 4.0, max_obstacles: 5}
grid:
  planner.d_s: [0.15, 0.25]
set: {t_max: 5.0}
"""


def test_a_table_of_the_version_before_resumes(tmp_path, capsys):
    spec = tmp_path / "spec.yaml"
    spec.write_text(OLD_SPEC)
    out = tmp_path / "out"
    out.mkdir()
    (out / "runs.csv").write_text(OLD_TABLE)
    assert main(["sweep", str(spec), "--out", str(out), "--workers", "1",
                 "--quiet"]) == 1  # both runs time out
    said = capsys.readouterr().out
    assert "2 of 2 runs" in said and "(2 from an earlier session)" in said
    assert "timeout 2" in said
    assert (out / "runs.csv").read_text() == OLD_TABLE  # nothing ran again


def test_a_cell_that_is_not_its_columns_kind_is_refused_by_line(tmp_path):
    from drake_adaptive.engine.sweep import load_spec, run_sweep
    spec = tmp_path / "spec.yaml"
    spec.write_text(OLD_SPEC)
    out = tmp_path / "out"
    out.mkdir()
    (out / "runs.csv").write_text(OLD_TABLE.replace(",5.0,", ",soon,", 1))
    with pytest.raises(TableError, match="line 2: sim_time: expected a "
                       "number, got 'soon'"):
        run_sweep(load_spec(spec), str(out), workers=1)


def test_a_benchmark_task_that_could_not_end_is_its_worlds_error_row():
    # Its worker died: the row names the task's suite, world and planner
    # (what the BARN table and the comparison group by).
    from drake_adaptive.benchmarks.barn import barn_tasks
    (task,) = barn_tasks("/data/BARN", [4], planner="bug2",
                         overrides=["planner.d_s=0.2"])
    assert task.overrides == (("planner.d_s", 0.2),)
    row = task.failed(RuntimeError("worker lost")).as_dict(
        BENCHMARK_COLUMNS)
    assert (row["suite"], row["world"], row["planner"], row["outcome"]) == (
        "barn", "barn_4", "bug2", "error")
    assert row["reason"] == "RuntimeError: worker lost"
    assert row["sim_time"] is None and row["wall_time"] is None


def test_a_success_without_its_time_scores_nan_not_an_exception():
    # A reused row may say barn_success true and barn_time null.
    row = RunRow(barn_success=True, barn_time=None, reference_length=10.0,
                 v_max=0.4)
    assert math.isnan(row.barn_score)
    assert row.as_dict(BENCHMARK_COLUMNS)["barn_score"] is None
