"""``sweep``: spec checks (one line per problem, exit 2), one table row per
run, resume after an interrupt, and the table as pandas reads it."""

import os
import signal
import textwrap

import pytest

from drake_adaptive.cli import main
from drake_adaptive.engine.sweep import (
    SweepSpecError, load_spec, read_table)

from cli_child import cli_child, next_lines


SPEC = """\
worlds:
  random: {seeds: {first: 10000, count: 3}, size: 4.0, max_obstacles: 5}
grid:
  planner.d_s: [0.15, 0.25]
  noise.range_sigma: [0.0, 0.02]
set: {t_max: 100.0}
"""
"""12 runs of small worlds (10001 and 10002 time out at t_max 100 s)."""


def _write(tmp_path, text, name="spec.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def test_a_bad_spec_is_one_line_per_problem_exit_2(tmp_path, capsys,
                                                   paper_scenario_path):
    spec = _write(tmp_path, f"""\
        worlds:
          files: [{paper_scenario_path('fig7_four_squares')}, none/*.yaml]
          random: {{seeds: [1, 1], colour: red}}
        grid:
          planner.d_x: [0.1]
          planner.d_s: [0.15, -1]
          sonar: [1]
          noise.range_sigma: []
        planners: [paper, nonesuch]
        seeds: [-1]
        extra: 1
        """)
    assert main(["sweep", str(spec), "--out", str(tmp_path / "o")]) == 2
    lines = capsys.readouterr().err.splitlines()
    expected = [
        "extra: unknown field",
        "worlds.files[1]: no file matches 'none/*.yaml'",
        "worlds.random.colour: unknown field",
        "worlds.random.seeds: a value is given twice",
        "grid.noise.range_sigma: expected a non-empty list",
        "planners[1]: unknown planner 'nonesuch'",
        "seeds[0]: expected an integer",
        "grid.planner.d_x[0]: no such scenario field",
        "grid.planner.d_s[1]: must be > 0, got -1",
        "grid.sonar[0]: is a group of fields",
    ]
    assert len(lines) == len(expected), lines
    for want in expected:
        assert any(line.startswith(f"drake-adaptive: error: {spec}: {want}")
                   for line in lines), (want, lines)
    assert not (tmp_path / "o").exists()


def test_spec_refuses_duplicate_keys_and_non_mappings(tmp_path):
    with pytest.raises(SweepSpecError, match="duplicate key"):
        load_spec(_write(tmp_path, "grid: {}\ngrid: {}\n"))
    with pytest.raises(SweepSpecError, match="expected a mapping"):
        load_spec(_write(tmp_path, "- 1\n"))
    with pytest.raises(SweepSpecError, match="not valid YAML"):
        load_spec(_write(tmp_path, "a: [\n"))


def test_every_combination_is_one_run_with_stable_ids(tmp_path):
    spec = load_spec(_write(tmp_path, SPEC + "seeds: [1, 2]\n"))
    tasks = list(spec.tasks())
    assert spec.count() == len(tasks) == 3 * 2 * 2 * 2
    assert len({t.run_id for t in tasks}) == len(tasks)
    again = load_spec(_write(tmp_path, SPEC + "seeds: [1, 2]\n", "b.yaml"))
    assert [t.run_id for t in again.tasks()] == [t.run_id for t in tasks]


@pytest.mark.slow
def test_interrupted_sweep_resumes_with_only_the_missing_runs(tmp_path):
    import pandas  # In the test extra: this test must run, never skip.
    spec = _write(tmp_path, SPEC)
    out = tmp_path / "out"
    with cli_child(["sweep", spec, "--out", out, "--workers", "1",
                    "--verbose"]) as proc:
        next_lines(proc, 5, "  random_")  # five runs finished, a line each
        os.killpg(proc.pid, signal.SIGINT)
        first_out, first_err = proc.communicate(timeout=120)
    assert proc.returncode == 130, first_err
    assert "Traceback" not in first_err
    assert "interrupted (SIGINT)" in first_out
    rows = read_table(out / "runs.csv")
    assert 5 <= len(rows) < 12

    status = main(["sweep", str(spec), "--out", str(out), "--workers", "1",
                   "--quiet"])
    assert status == 1  # some runs time out
    table = pandas.read_csv(out / "runs.csv")
    assert len(table) == 12 and table["run_id"].is_unique
    # The first rows are kept as they were: only the missing ones ran.
    assert list(table["run_id"][:len(rows)]) == [r.run_id for r in rows]
    assert set(table.columns) >= {
        "run_id", "world", "planner", "seed", "planner.d_s",
        "noise.range_sigma", "outcome", "goal_miss", "sim_time",
        "path_length", "min_clearance", "wall_time", "reason"}
    assert table["outcome"].isin(["reached", "timeout"]).all()
    timed_out = set(table.loc[table["outcome"] == "timeout", "world"])
    assert timed_out == {"random_10001", "random_10002"}
    assert sorted(table["planner.d_s"].unique()) == [0.15, 0.25]
    for name in ("summary_planner.d_s.png", "summary_noise.range_sigma.png"):
        assert (out / name).stat().st_size > 10_000

    # Nothing is left to do: a third run adds no row.
    assert main(["sweep", str(spec), "--out", str(out), "--quiet"]) == 1
    assert len(read_table(out / "runs.csv")) == 12


def test_a_table_of_another_spec_is_refused(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "runs.csv").write_text("run_id,world,other\n")
    spec = _write(tmp_path, SPEC)
    assert main(["sweep", str(spec), "--out", str(out)]) == 2
    assert "written by a sweep with other columns" in capsys.readouterr().err


def _row(d_s, outcome, path, time, clearance, planner="paper"):
    # As the table's cells read back: text, empty for "not measured".
    from drake_adaptive.engine.sweep import table_row
    return table_row({
        "run_id": f"{d_s}{outcome}{path}", "world": "w", "start": "0",
        "planner": planner, "seed": "0", "planner.d_s": d_s,
        "outcome": outcome, "goal_miss": "0.04", "sim_time": time,
        "path_length": path, "min_clearance": clearance, "wall_time": "0.1",
        "reason": ""})


def test_sweep_summary_shows_clearance_path_and_time_to_arrive():
    from drake_adaptive.viz.sweep import plot_sweep_summary
    rows = [_row("0.15", "reached", "4.0", "100.0", "0.10"),
            _row("0.15", "reached", "6.0", "140.0", "0.30"),
            # A timeout's path and time say nothing of arriving: not drawn.
            _row("0.15", "timeout", "90.0", "1500.0", "-0.05"),
            _row("0.25", "reached", "5.0", "120.0", ""),
            _row("0.25", "stuck", "70.0", "400.0", "0.20")]
    figure = plot_sweep_summary(rows, "planner.d_s")
    axes = {ax.get_ylabel(): ax for ax in figure.axes if ax.get_ylabel()}
    assert set(axes) == {"success rate (reached / runs)", "min clearance (m)",
                         "share of runs", "path length (m)",
                         "time to arrive (s)"}

    def medians(label):
        line = next(l for l in axes[label].lines if l.get_marker() == "o")
        return list(line.get_ydata())
    assert medians("success rate (reached / runs)") == [2 / 3, 1 / 2]
    assert medians("path length (m)") == [5.0, 5.0]
    assert medians("time to arrive (s)") == [120.0, 120.0]
    # Clearance counts every run with obstacles, the timeout's collision too.
    assert medians("min clearance (m)") == [0.10, 0.20]
    worst = next(l for l in axes["min clearance (m)"].lines
                 if l.get_marker() == "v")
    assert list(worst.get_ydata()) == [-0.05, 0.20]
    import matplotlib.pyplot as plt
    plt.close(figure)


def test_table_numbers_are_written_at_the_precision_they_carry():
    from drake_adaptive.engine.sweep import _cell, number_text
    assert number_text(219 * 0.1) == "21.9"  # 21.900000000000002 in binary
    assert number_text(0.1 + 0.2) == "0.3"
    assert number_text(1 / 3) == "0.333333333333"
    assert float(number_text(12.345678901)) == 12.345678901
    assert _cell(219 * 0.1) == "21.9" and _cell(None) == "" and _cell(3) == 3


def test_summary_axes_carry_units_and_planners_lines_differ(tmp_path):
    from drake_adaptive.engine.sweep import read_table
    from drake_adaptive.viz.sweep import axis_label, plot_sweep_summary
    assert axis_label("planner.d_s") == "planner.d_s (m)"
    assert axis_label("sonar.beam_width_deg") == "sonar.beam_width_deg (°)"
    assert axis_label("robot.v_max") == "robot.v_max (m/s)"
    assert axis_label("planner.hit_radius") == "planner.hit_radius"
    spec = _write(tmp_path, SPEC.replace(
        "  noise.range_sigma: [0.0, 0.02]\n", "") + "planners: [paper, "
        "extended]\n")
    out = tmp_path / "out"
    assert main(["sweep", str(spec), "--out", str(out), "--workers", "1",
                 "--quiet"]) in (0, 1)
    figure = plot_sweep_summary(read_table(out / "runs.csv"), "planner.d_s")
    rate = figure.axes[0]
    assert rate.get_xlabel() == "planner.d_s (m)"
    assert 1.0 < rate.get_ylim()[1] <= 1.15  # room for n=, not 1.2
    assert max(rate.get_yticks()) == 1.0
    lines = [line for line in rate.get_lines() if line.get_label() in (
        "paper", "extended")]
    assert len(lines) == 2
    assert lines[0].get_linestyle() != lines[1].get_linestyle()
    assert lines[0].get_marker() != lines[1].get_marker()
