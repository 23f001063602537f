"""The paper-style figures: phases, letters, and the files written."""

import subprocess
import sys
import types

import matplotlib.image
import numpy as np
import pytest
from matplotlib.collections import LineCollection

from drake_adaptive import load_scenario, simulate
from drake_adaptive.mode import Mode
from drake_adaptive.viz.plotting import (
    AVOIDANCE, MODE_COLORS, SELF_ROTATION, TRACKING, plot_time_series,
    plot_trajectories, plt, sustained_phases, switch_points,
    write_scenario_figures)

from conftest import SCENARIOS

T, A, CW, CCW, GOAL = (Mode.MOTION_TRACKING, Mode.OBSTACLE_AVOIDANCE,
                       Mode.SELF_ROTATION_CW, Mode.SELF_ROTATION_CCW,
                       Mode.GOAL_REACHED)


def _modes(*spans):
    """Mode samples from (mode, seconds) spans at 0.1 s per sample."""
    modes = []
    for mode, seconds in spans:
        modes += [int(mode)] * int(round(seconds * 10))
    return np.asarray(modes), np.arange(len(modes)) * 0.1


def _kinds(phases):
    return [p.kind for p in phases]


def test_blips_inside_a_phase_are_merged_into_it():
    modes, times = _modes((T, 0.1), (A, 8.0), (CCW, 0.2), (A, 0.3),
                          (CW, 0.1), (T, 0.2), (A, 6.0), (T, 5.0), (GOAL, 0.1))
    phases = sustained_phases(times, modes, min_duration=2.0)
    assert _kinds(phases) == [AVOIDANCE, TRACKING]
    assert phases[0].first == 0 and phases[-1].stop == len(modes)
    assert phases[1].t_start == pytest.approx(times[phases[1].first - 1])


def test_a_sustained_self_rotation_is_its_own_phase():
    modes, times = _modes((T, 3.0), (A, 4.0), (CW, 2.5), (A, 4.0))
    assert _kinds(sustained_phases(times, modes, min_duration=2.0)) == [
        TRACKING, AVOIDANCE, SELF_ROTATION, AVOIDANCE]
    # With a longer minimum the turn is a blip of the avoidance.
    assert _kinds(sustained_phases(times, modes, min_duration=3.0)) == [
        TRACKING, AVOIDANCE]


def test_letters_run_on_through_the_starts():
    first = types.SimpleNamespace(start_index=0, **dict(zip(
        ("modes", "times"), _modes((T, 5.0), (A, 5.0), (T, 5.0)))))
    second = types.SimpleNamespace(start_index=1, **dict(zip(
        ("modes", "times"), _modes((A, 5.0), (T, 5.0)))))
    _, points = switch_points([first, second])
    assert [(p.letter, p.start_index, p.before, p.after) for p in points] == [
        ("a", 0, TRACKING, AVOIDANCE), ("b", 0, AVOIDANCE, TRACKING),
        ("c", 1, AVOIDANCE, TRACKING)]
    # The switch is where the old phase's last move ended.
    assert points[0].sample == 49 and points[0].time == pytest.approx(4.9)


@pytest.fixture(scope="module")
def fig8():
    scenario = load_scenario(SCENARIOS / "fig8_u_shapes.yaml")
    return scenario, [simulate(scenario, k) for k in range(2)]


@pytest.fixture(scope="module")
def fig9():
    scenario = load_scenario(SCENARIOS / "fig9_cluttered_maze.yaml")
    return scenario, [simulate(scenario, 0)]


def test_fig8_switches_follow_the_paper(fig8):
    # Section IV: from (3, 1) tracking to a, avoidance (right turn) to b,
    # tracking to the object; from (2.5, 2.5) avoidance to c, tracking.
    _, results = fig8
    phases, points = switch_points(results)
    assert [_kinds(p) for p in phases] == [
        [TRACKING, AVOIDANCE, TRACKING], [AVOIDANCE, TRACKING]]
    assert [p.letter for p in points] == ["a", "b", "c"]


def test_fig9_switches_follow_the_paper(fig9):
    # The paper's a-b is a turn inside avoidance, so its b..f are our a..e.
    _, results = fig9
    phases, points = switch_points(results)
    assert _kinds(phases[0]) == [AVOIDANCE, TRACKING] * 3
    assert [p.letter for p in points] == list("abcde")


def test_path_is_coloured_tick_by_tick(fig9):
    scenario, results = fig9
    figure = plot_trajectories(scenario, results)
    ax = figure.axes[0]
    (lines,) = [c for c in ax.collections if isinstance(c, LineCollection)]
    colours = lines.get_colors()
    result = results[0]
    assert len(colours) == len(result.poses) - 1
    turning = sum(Mode(int(m)).is_self_rotation for m in result.modes[1:])
    assert turning > 0  # this run has self-rotation blips to show
    green = matplotlib.colors.to_rgba(MODE_COLORS[SELF_ROTATION])
    assert sum(np.allclose(c, green) for c in colours) == turning
    letters = {t.get_text() for t in ax.texts}
    assert set("abcde") <= letters and "f" not in letters
    assert ax.get_xlabel() == "u (m)" and ax.get_aspect() == 1.0
    plt.close(figure)


def test_time_series_has_the_four_panels(fig9):
    scenario, results = fig9
    figure = plot_time_series(scenario, results[0])
    labels = [ax.get_ylabel() for ax in figure.axes]
    assert labels[:4] == ["d_ro (m)", "mode", "wheel speed (m/s)", "sonar"]
    bounds = sorted(line.get_ydata()[0] for line in figure.axes[2].lines
                    if line.get_linestyle() == "--")
    assert bounds == [-scenario.robot.v_max, scenario.robot.v_max]
    plt.close(figure)


def test_write_scenario_figures(tmp_path, fig8):
    scenario, results = fig8
    jobs = [(scenario, r.start_index) for r in results]
    written = write_scenario_figures(jobs, results, tmp_path, progress=False)
    names = sorted(p.rsplit("/", 1)[-1] for p in written)
    assert names == ["fig8_u_shapes.png", "fig8_u_shapes_s1_series.png",
                     "fig8_u_shapes_s2_series.png"]
    image = matplotlib.image.imread(tmp_path / "fig8_u_shapes.png")
    assert image.shape[1] > image.shape[0] > 800
    assert image[..., :3].std() > 0.05  # not blank


def test_cli_plot_refuses_bad_output(tmp_path):
    run = subprocess.run(
        [sys.executable, "-m", "drake_adaptive.cli", "plot",
         str(SCENARIOS / "fig8_u_shapes.yaml"), "-o",
         str(tmp_path / "figure.jpg")], capture_output=True, text=True)
    assert run.returncode == 2
    assert len(run.stderr.strip().splitlines()) == 1
    assert "figure.jpg" in run.stderr
