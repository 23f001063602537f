"""``drake-adaptive barn`` on the vendored worlds, and the summary rules."""

import json
import os

import pytest

from drake_adaptive.cli import main
from drake_adaptive.cli.barn import parse_worlds
from drake_adaptive.cli._common import BadInput
from drake_adaptive.benchmarks.summary import summarize
from drake_adaptive.loop.rows import RunRow
from drake_adaptive.worlds.overrides import apply_overrides
from drake_adaptive.worlds.scenario import Scenario

DATA = os.path.join(os.path.dirname(__file__), "data", "barn")


def test_parse_worlds():
    assert parse_worlds("0,2,4") == [0, 2, 4]
    assert parse_worlds("0:300:2")[:3] == [0, 2, 4]
    assert len(parse_worlds("0:300:2")) == 150
    assert parse_worlds("4,0:3") == [4, 0, 1, 2]
    for bad in ("a", "0:10:0", "-1", "1:2:3:4", ""):
        with pytest.raises(BadInput):
            parse_worlds(bad)


def test_missing_world_is_one_line_exit_2(capsys):
    assert main(["barn", DATA, "--worlds", "0:6"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert "3 of 6 worlds missing" in err[0] and "K = 1, 3, 5" in err[0]


def test_unknown_planner_and_bad_set(capsys):
    assert main(["barn", DATA, "--worlds", "0", "--planner", "nope"]) == 2
    assert main(["barn", DATA, "--worlds", "0", "--set", "planner.x=1"]) == 2
    err = capsys.readouterr().err
    assert "unknown" in err and "planner.x: no such scenario field" in err


def test_a_ring_setting_is_checked_for_the_planner_that_runs(capsys):
    """``--set sonar.ring=laser270`` with ``--planner extended`` (the
    laser at 2 m/s of docs/notes/2026-12-25-any-ring.md) runs; the
    world files' own planner, the paper's, would refuse the ring, and
    without --planner it still does."""
    ring = ["--set", "sonar.ring=laser270", "--set", "sonar.max_range=4.0",
            "--set", "robot.v_max=2.0", "--set", "robot.a_max=2.0",
            "--set", "t_max=3"]
    code = main(["barn", DATA, "--worlds", "0", "--planner", "extended",
                 "--workers", "1", "--json", "--quiet", *ring])
    out = capsys.readouterr().out.strip().splitlines()
    assert code in (0, 1), out
    row = json.loads(out[0])
    assert row["planner"] == "extended" and row["outcome"] != "error", row
    assert main(["barn", DATA, "--worlds", "0", "--quiet", *ring]) == 2
    assert "the paper planner needs the paper's eight sonars" in (
        capsys.readouterr().err)


def test_one_world_json_and_figure(tmp_path, capsys):
    # World 4 ends stuck within some 500 s of simulated time (a few s).
    code = main(["barn", DATA, "--worlds", "4", "--workers", "1", "--json",
                 "--quiet", "--out", str(tmp_path)])
    lines = capsys.readouterr().out.strip().splitlines()
    row, summary = json.loads(lines[0]), json.loads(lines[1])["summary"]
    assert code == (1 if row["outcome"] == "collision" else 0)
    assert row["world"] == "barn_4" and row["reachable"] is True
    assert row["reference_length"] == pytest.approx(11.93, abs=0.01)
    assert row["path_ratio"] == pytest.approx(
        row["path_length"] / row["reference_length"], rel=1e-4)
    assert row["min_clearance"] is not None
    assert summary["runs"] == 1 and summary["reachable"] == 1
    saved = json.load(open(tmp_path / "barn_paper.json"))
    assert saved["runs"][0]["outcome"] == row["outcome"]
    assert (tmp_path / "barn_paper.png").stat().st_size > 10_000


def test_body_radius_reaches_the_scenario(tmp_path, capsys):
    # A body too large for the field: the world cannot be loaded for it,
    # which is an error row and bad input (exit 2, issue 18), not a crash.
    code = main(["barn", DATA, "--worlds", "0", "--workers", "1", "--json",
                 "--quiet", "--body-radius", "2.5"])
    captured = capsys.readouterr()
    row = json.loads(captured.out.splitlines()[0])
    assert code == 2 and row["outcome"] == "error"
    assert "body_radius" in row["reason"]
    assert captured.err.splitlines() == [captured.err.strip()]
    assert "bad input in 1 of 1 worlds: barn_0" in captured.err


def test_summary_counts_over_reachable():
    def run(outcome, reachable, ratio=1.2):
        # Decided by both grids (a world leaves the denominator only when
        # proved unreachable; see test_judge_criteria for undecided ones).
        return RunRow(suite="t", world="w", planner="p",
                      outcome=outcome, reachable=reachable,
                      reachability_certain=True, path_length=ratio * 10.0,
                      reference_length=10.0, sim_time=100.0)
    runs = [run("reached", True), run("reached", True, 1.4),
            run("stuck", True), run("stuck", False), run("timeout", False),
            run("collision", True)]
    s = summarize(runs)
    assert s["reachable"] == 4 and s["success"] == 0.5
    assert s["stuck"] == 2 and s["timeout"] == 1 and s["collision"] == 1
    assert s["right_refusals"] == 2
    assert s["mean_path_ratio"] == pytest.approx(1.3)


def test_overrides():
    original = Scenario()
    scenario = apply_overrides(original, ["planner.d_s=0.12",
                                          "sonar.rays_per_beam=5"])
    assert original == Scenario()  # a copy: the one parser never mutates
    assert scenario.planner.d_s == 0.12
    assert scenario.sonar.rays_per_beam == 5
    for bad in ("planner.d_s", "planner.d_s=abc", "nope.x=1"):
        with pytest.raises(ValueError):
            apply_overrides(scenario, [bad])




def test_robot_multibody_refuses_the_peer_and_a_body_radius(capsys):
    # The navground peer moves its own agent, and the shipped model's body
    # is its own 0.2 m: each a one-line refusal (exit 2) before any run.
    assert main(["barn", DATA, "--worlds", "0", "--robot", "multibody",
                 "--planner", "navground-hl"]) == 2
    assert main(["barn", DATA, "--worlds", "0", "--robot", "multibody",
                 "--body-radius", "0.335"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2
    assert "navground" in err[0] and "--robot kinematic" in err[0]
    assert "--body-radius" in err[1]


def test_robot_multibody_is_a_task_of_its_own():
    # The robot is part of a multibody task's key (its rows never resume a
    # kinematic batch's), not of a kinematic one (whose run ids stay).
    from drake_adaptive.benchmarks.barn import barn_tasks
    from drake_adaptive.cli.barn import _stem_name
    kinematic, = barn_tasks(DATA, [0], planner="extended")
    physics, = barn_tasks(DATA, [0], planner="extended", robot="multibody")
    assert physics.world.robot == "multibody"
    assert physics.run_id != kinematic.run_id
    assert kinematic.world.key() == (
        f"barn:{os.path.abspath(DATA)}:0:None")

    class Args:
        planner, robot = "extended", "multibody"
    assert _stem_name(Args) == "extended_multibody"
    Args.robot = "kinematic"
    assert _stem_name(Args) == "extended"


def test_robot_multibody_drives_the_shipped_robot_among_barns_cylinders(
        tmp_path, capsys):
    # Two seconds of world 0 on each robot: the multibody robot (its wheels
    # slip as they spin up) covers less than eq. (2)'s in the same time,
    # so the row is the physics' own; --out keeps its files apart.
    rows = {}
    for robot in ("kinematic", "multibody"):
        code = main(["barn", DATA, "--worlds", "0", "--workers", "1",
                     "--json", "--quiet", "--planner", "extended",
                     "--robot", robot, "--set", "t_max=2",
                     "--out", str(tmp_path)])
        lines = capsys.readouterr().out.strip().splitlines()
        rows[robot] = json.loads(lines[0])
        assert code == 0 and json.loads(lines[1])["robot"] == robot
        assert rows[robot]["outcome"] == "timeout"
    assert (tmp_path / "barn_extended_multibody.json").exists()
    assert (tmp_path / "barn_extended.json").exists()
    assert 0.3 < rows["multibody"]["path_length"] < (
        rows["kinematic"]["path_length"] - 0.005)
def test_barn_figure_ticks_only_worlds_run_and_legend_clear_of_100_s():
    from drake_adaptive.loop.rows import RunRow
    from drake_adaptive.viz.barn import BARN_TIME_LIMIT, plot_barn
    runs = [RunRow(suite="barn", world=f"barn_{k}", planner="extended",
                   outcome="reached", reachable=True, path_length=10.0,
                   reference_length=11.0, sim_time=30.0 + k,
                   barn_time=29.0 + k, barn_success=True, v_max=0.4)
            for k in (0, 2, 4)]
    figure = plot_barn(runs, DATA)
    figure.canvas.draw()
    paths, times = figure.axes[:2]
    for ax in (paths, times):
        assert list(ax.get_xticks()) == [0, 2, 4]
    legend = times.get_legend().get_window_extent()
    line = times.transData.transform((0.0, BARN_TIME_LIMIT))[1]
    assert legend.y0 > line  # The legend sits above the 100 s line.
    many = [r.replace(world=f"barn_{k}") for k in range(0, 300, 2)
            for r in runs[:1]]
    ticks = plot_barn(many, DATA).axes[0].get_xticks()
    assert len(ticks) <= 16 and set(ticks) <= set(range(0, 300, 2))
