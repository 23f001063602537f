"""``--set FIELD=VALUE`` on the commands that run one scenario (simulate,
plot, diagram, animate): the run is the run of the scenario file with that
field changed, and a setting the file's checks refuse is one line, exit 2,
before anything runs."""

import json

import pytest

from drake_adaptive.loop.simulate import simulate
from drake_adaptive.worlds.overrides import apply_overrides
from drake_adaptive.worlds.scenario import load_scenario

from conftest import SCENARIOS

FIG9 = SCENARIOS / "fig9_cluttered_maze.yaml"


def _row(cli, *settings, status=0):
    """The JSON row of fig. 9 S1 with ``extended``; ``status`` the exit
    status expected (1: not reached)."""
    run = cli("simulate", FIG9, "--start", "1", "--json", "--quiet",
              "--planner", "extended", *settings)
    assert run.returncode == status, run.stderr
    (line,) = run.stdout.splitlines()
    return json.loads(line)


def test_a_setting_runs_what_the_changed_scenario_runs(cli):
    changed = _row(cli, "--set", "robot.v_max=0.6", "--set",
                   "planner.d_s=0.3")
    scenario = load_scenario(FIG9)
    scenario.planner_kind = "extended"
    expected = simulate(apply_overrides(
        scenario, ["robot.v_max=0.6", "planner.d_s=0.3"]), 0)
    assert changed["sim_time"] == expected.sim_time
    assert changed["path_length"] == pytest.approx(expected.path_length,
                                                   abs=1e-6)
    unchanged = _row(cli)
    assert (changed["sim_time"], changed["path_length"]) != (
        unchanged["sim_time"], unchanged["path_length"])


def test_a_setting_of_the_run_itself_takes(cli):
    row = _row(cli, "--set", "t_max=5", status=1)
    assert row["outcome"] == "timeout"
    assert row["sim_time"] == pytest.approx(5.0)


def test_a_ring_setting_is_checked_against_the_planner_chosen(cli):
    # The paper's planner reads eight sonars only; extended any ring.
    refused = cli("simulate", FIG9, "--start", "1", "--quiet", "--set",
                  "sonar.ring=ring16")
    assert refused.returncode == 2
    assert "sonar.angles_deg" in refused.stderr
    assert _row(cli, "--set", "sonar.ring=ring16")["outcome"] == "reached"


@pytest.mark.parametrize("command", ["simulate", "plot", "diagram",
                                     "animate"])
@pytest.mark.parametrize("setting, words", [
    ("planner.d_s=-1", "planner.d_s: must be > 0"),
    ("planner.nope=1", "planner.nope: no such scenario field"),
    ("robot.v_max", "expected FIELD=VALUE"),
])
def test_a_refused_setting_is_one_line_before_anything_runs(
        cli, tmp_path, command, setting, words):
    output = {"simulate": [], "plot": ["-o", tmp_path / "f.png"],
              "diagram": ["-o", tmp_path / "d.dot"],
              "animate": ["-o", tmp_path / "a.html"]}[command]
    run = cli(command, FIG9, *output, "--set", setting)
    assert run.returncode == 2, run.stderr
    assert len(run.stderr.strip().splitlines()) == 1, run.stderr
    assert words in run.stderr
    assert run.stdout == ""
    assert not list(tmp_path.iterdir())


def test_plot_and_diagram_take_the_setting(cli, tmp_path):
    figure = tmp_path / "fig9.png"
    run = cli("plot", FIG9, "-o", figure, "--start", "1", "--quiet",
              "--set", "planner_kind=extended")
    assert run.returncode == 0, run.stderr
    assert figure.stat().st_size > 0
    dot = tmp_path / "loop.dot"
    run = cli("diagram", FIG9, "-o", dot, "--set", "planner_kind=extended",
              "--set", "sonar.ring=ring16")
    assert run.returncode == 0, run.stderr
    # The file's planner is the paper's; the setting's is drawn.
    text = dot.read_text()
    assert "ExtendedPlanner" in text and "AdaptivePathPlanner" not in text
