"""The paper-style figures: phases, letters, and the files written."""

import math
import subprocess
import sys
import types

import matplotlib.image
import numpy as np
import pytest
from matplotlib.collections import LineCollection

from drake_adaptive import load_scenario, simulate
from drake_adaptive.mode import Mode
from drake_adaptive.viz.figures import (
    paper_letters, plot_time_series, plot_trajectories, plt,
    write_scenario_figures)
from drake_adaptive.viz.phases import (
    run_switches, sustained_phases, switch_points)
from drake_adaptive.viz.style import (
    AVOIDANCE, MODE_COLORS, SELF_ROTATION, TRACKING, number, point)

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


def test_letters_are_per_run():
    # Each run is lettered on its own and named with its start, so a
    # switch has one name in every view: with or without the other start.
    first = types.SimpleNamespace(start_index=0, **dict(zip(
        ("modes", "times"), _modes((T, 5.0), (A, 5.0), (T, 5.0)))))
    second = types.SimpleNamespace(start_index=1, **dict(zip(
        ("modes", "times"), _modes((A, 5.0), (T, 5.0)))))
    _, points = switch_points([first, second])
    assert [(p.label, p.before, p.after) for p in points] == [
        ("S1 a", TRACKING, AVOIDANCE), ("S1 b", AVOIDANCE, TRACKING),
        ("S2 a", AVOIDANCE, TRACKING)]
    _, alone = switch_points([second])
    assert [p.label for p in alone] == ["S2 a"]
    assert [p.label for p in run_switches(second)[1]] == ["S2 a"]
    # The switch is where the old phase's last move ended.
    assert points[0].sample == 49 and points[0].time == pytest.approx(4.9)


def test_numbers_are_rounded_for_people():
    assert number(2.4154845105922655) == "2.42"
    assert number(3.0) == "3" and number(-0.0001) == "0"
    assert point((2.4154845105922655, 1.0461923)) == "(2.42, 1.05)"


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
    scenario, results = fig8
    phases, points = switch_points(results)
    assert [_kinds(p) for p in phases] == [
        [TRACKING, AVOIDANCE, TRACKING], [AVOIDANCE, TRACKING]]
    assert [p.label for p in points] == ["S1 a", "S1 b", "S2 a"]
    assert paper_letters(scenario, points) == {
        "S1 a": "a", "S1 b": "b", "S2 a": "c"}


def test_fig8_letters_agree_between_views(fig8):
    # The second start's switch is "S2 a" in the trajectory figure of both
    # starts, in the figure of S2 alone and in S2's time series.
    scenario, results = fig8

    def labels(figure):
        return {t.get_text() for ax in figure.axes for t in ax.texts}
    both = plot_trajectories(scenario, results)
    alone = plot_trajectories(scenario, results[1:])
    series = plot_time_series(scenario, results[1])
    assert "S2 a" in labels(both) & labels(alone) & labels(series)
    assert "S1 a" not in labels(alone) | labels(series)
    # Fig. 8's mapping to the paper's letters is on the figure.
    assert any("S2 a = c" in text for text in labels(both))
    for figure in (both, alone, series):
        plt.close(figure)


def test_fig9_switches_follow_the_paper(fig9):
    # The paper's a-b is a turn inside avoidance, so its b..f are our a..e;
    # the figure says so.
    scenario, results = fig9
    phases, points = switch_points(results)
    assert _kinds(phases[0]) == [AVOIDANCE, TRACKING] * 3
    assert [p.letter for p in points] == list("abcde")
    assert paper_letters(scenario, points) == dict(zip(
        [f"S1 {x}" for x in "abcde"], "bcdef"))
    figure = plot_trajectories(scenario, results)
    texts = " ".join(t.get_text() for ax in figure.axes for t in ax.texts)
    assert "S1 a = b" in texts and "S1 e = f" in texts
    assert "its b–f" in texts
    plt.close(figure)


def test_s1_is_drawn_on_the_robots_left():
    # A robot heading +y: its left is -x, its right +x. The beams drawn in
    # the trajectory figure (at the start) must say so.
    scenario = load_scenario(SCENARIOS / "fig8_u_shapes.yaml")
    n = 30
    pose = [3.0, 1.0, math.pi / 2]
    run = types.SimpleNamespace(
        scenario=scenario.name, start_index=0, start=pose,
        outcome="timeout", sim_time=0.1 * (n - 1), min_clearance=0.5,
        times=np.arange(n) * 0.1, poses=np.tile(pose, (n, 1)),
        modes=np.full(n, int(T)), ranges=np.full((n, 8), 0.4),
        wheel_velocities=np.zeros((n, 2)))
    figure = plot_trajectories(scenario, [run])
    lines = {line.get_gid(): line for line in figure.axes[0].lines
             if line.get_gid()}
    for sensor, direction in (("sonar-s1", -1.0), ("sonar-s8", 1.0)):
        x, y = lines[sensor].get_xdata(), lines[sensor].get_ydata()
        # From the body edge outwards, along -x for s1 and +x for s8.
        assert direction * (x[1] - x[0]) == pytest.approx(0.4)
        assert direction * (x[0] - pose[0]) == pytest.approx(
            scenario.sonar.mount_radius)
        assert y[0] == pytest.approx(pose[1]) and y[1] == pytest.approx(
            pose[1])
    plt.close(figure)


def test_the_goal_is_written_rounded_in_the_legend(fig8):
    scenario, results = fig8
    import dataclasses
    odd = dataclasses.replace(scenario, goal=[3.0000000001, 5.4999999999])
    figure = plot_trajectories(odd, results[:1])
    legend = figure.axes[1].get_legend()
    assert "object (3, 5.5)" in [t.get_text() for t in legend.get_texts()]
    plt.close(figure)


def test_two_starts_have_two_line_styles(fig8):
    scenario, results = fig8
    figure = plot_trajectories(scenario, results)
    styles = {}
    for c in figure.axes[0].collections:
        if isinstance(c, LineCollection) and (c.get_gid() or "").startswith(
                "path-"):
            styles.setdefault(float(c.get_linewidth()[0]), set()).add(
                str(c.get_linestyle()[0]))
    assert len(styles) == 2, styles
    plt.close(figure)


def test_path_is_coloured_tick_by_tick(fig9):
    scenario, results = fig9
    figure = plot_trajectories(scenario, results)
    ax = figure.axes[0]
    result = results[0]
    turning = sum(Mode(int(m)).is_self_rotation for m in result.modes[1:])
    assert turning > 0  # this run has self-rotation blips to show
    # Every tick's segment is drawn once, in its mode's colour.
    drawn = {kind: 0 for kind in MODE_COLORS}
    for c in ax.collections:
        gid = c.get_gid() or ""
        if isinstance(c, LineCollection) and gid.startswith("path-"):
            kind = gid[len("path-"):]
            assert np.allclose(c.get_colors()[0],
                               matplotlib.colors.to_rgba(MODE_COLORS[kind]))
            drawn[kind] += sum(len(p) - 1 for p in c.get_segments())
    assert sum(drawn.values()) == len(result.poses) - 1
    assert drawn[SELF_ROTATION] == turning
    labels = {t.get_text() for t in ax.texts}
    assert {f"S1 {x}" for x in "abcde"} <= labels and "S1 f" not in labels
    assert ax.get_xlabel() == "u (m)" and ax.get_aspect() == 1.0
    plt.close(figure)


def test_time_series_has_the_five_panels(fig9):
    scenario, results = fig9
    figure = plot_time_series(scenario, results[0])
    labels = [ax.get_ylabel() for ax in figure.axes]
    assert labels[:5] == ["d_ro (m)", "clearance (m)", "mode",
                          "wheel speed (m/s)", "sonar"]
    bounds = sorted(line.get_ydata()[0] for line in figure.axes[3].lines
                    if line.get_linestyle() == "--")
    assert bounds == [-scenario.robot.v_max, scenario.robot.v_max]
    # min_clearance is marked, named and equals the result's.
    texts = [t.get_text() for t in figure.axes[1].texts]
    assert f"min_clearance {number(results[0].min_clearance, 3)} m" in texts
    notes = [t.get_text() for t in figure.texts]
    assert any("not bounded by d_s" in t for t in notes)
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


@pytest.fixture(scope="module")
def fig7():
    scenario = load_scenario(SCENARIOS / "fig7_four_squares.yaml")
    return scenario, [simulate(scenario, k) for k in range(3)]


def _legend_texts(figure):
    return [t.get_text() for t in figure.axes[1].get_legend().get_texts()]


def test_the_legend_names_only_the_starts_drawn(fig8):
    scenario, results = fig8
    alone = plot_trajectories(scenario, results[1:])
    texts = _legend_texts(alone)
    assert not [t for t in texts if "S1" in t], texts
    assert "start S2" in texts and "path from S2" in texts
    assert any(t.startswith("S2 a: switch of S2's run") for t in texts)
    both = plot_trajectories(scenario, results)
    texts = _legend_texts(both)
    assert "start S1, S2" in texts
    assert any(t.startswith("S1 a: switch of S1's run") for t in texts)
    for figure in (alone, both):
        plt.close(figure)


def _extent(text, renderer):
    patch = text.get_bbox_patch()
    return (patch or text).get_window_extent(renderer)


def _points_inside(extent, points, margin=1.0):
    x0, y0, x1, y1 = (extent.x0 + margin, extent.y0 + margin,
                      extent.x1 - margin, extent.y1 - margin)
    return int(np.sum((points[:, 0] > x0) & (points[:, 0] < x1)
                      & (points[:, 1] > y0) & (points[:, 1] < y1)))


def _gap(a, b) -> float:
    """Pixels between two boxes (0 when they touch or overlap)."""
    return float(np.hypot(max(a.x0 - b.x1, b.x0 - a.x1, 0.0),
                          max(a.y0 - b.y1, b.y0 - a.y1, 0.0)))


CLEAR_PX = 4.0
"""A label's box keeps this many pixels (at matplotlib's 100 dpi, about
0.04 m in a 6 m world) from every other label and every point of every
path."""


@pytest.fixture(scope="module")
def fig10():
    scenario = load_scenario(SCENARIOS / "fig10_mixed_shapes.yaml")
    return scenario, [simulate(scenario, 0)]


@pytest.mark.parametrize("world", ["fig7", "fig8", "fig9", "fig10"])
def test_labels_are_clear_of_each_other_and_of_the_paths(world, request):
    # Fig. 7's switches crowd at (3.6-4, 2.2-2.8): three runs pass there.
    scenario, results = request.getfixturevalue(world)
    figure = plot_trajectories(scenario, results)
    ax = figure.axes[0]
    figure.canvas.draw()
    renderer = figure.canvas.get_renderer()
    names = {f"S{k + 1}" for k in range(len(results))}
    labels = [t for t in ax.texts if t.get_text() in names
              or t.get_text()[:2] in names and len(t.get_text()) > 2]
    assert len(labels) >= len(results) + 1
    boxes = [_extent(t, renderer) for t in labels]
    for i, a in enumerate(boxes):
        for j, b in enumerate(boxes[:i]):
            assert _gap(a, b) >= CLEAR_PX, (labels[i].get_text(),
                                            labels[j].get_text())
    path = np.vstack([np.vstack(c.get_segments()) for c in ax.collections
                      if isinstance(c, LineCollection)
                      and (c.get_gid() or "").startswith("path-")])
    path = ax.transData.transform(path)
    for text, box in zip(labels, boxes):
        assert _points_inside(box, path, margin=-CLEAR_PX) == 0, (
            text.get_text())
    # No box over an echo ray (sonar to echo, the solid beams), sampled
    # along each: Fig. 10's S1 d once covered one.
    echoes = [line for line in ax.lines if (line.get_gid() or "").startswith(
        "sonar-") and line.get_linestyle() == "-"]
    assert echoes
    rays = ax.transData.transform(np.vstack([np.column_stack([
        np.linspace(*line.get_xdata(), 50), np.linspace(*line.get_ydata(), 50)])
        for line in echoes]))
    for text, box in zip(labels, boxes):
        assert _points_inside(box, rays) == 0, text.get_text()
    plt.close(figure)


def test_time_series_extremes_and_letters_stay_in_view(fig8, fig9):
    # fig8 S2's least clearance is at t = 0, on the axis's edge: its dot
    # is drawn whole (unclipped). fig9's close letters S1 c and S1 d sit
    # side by side on one line, under the figure's subtitle.
    scenario, results = fig8
    figure = plot_time_series(scenario, results[1])
    dot = [line for line in figure.axes[1].get_lines()
           if line.get_marker() == "o"]
    assert len(dot) == 1 and dot[0].get_clip_on() is False
    plt.close(figure)
    scenario, results = fig9
    figure = plot_time_series(scenario, results[0])
    figure.canvas.draw()
    renderer = figure.canvas.get_renderer()
    letters = [t for t in figure.axes[0].texts if t.get_text().startswith(
        "S1 ")]
    boxes = [t.get_window_extent(renderer) for t in letters]
    subtitle = [t for t in figure.texts if "Paper's letters" in
                t.get_text()][0].get_window_extent(renderer)
    for text, box in zip(letters, boxes):
        assert box.y1 < subtitle.y0, text.get_text()
    for i, a in enumerate(boxes):
        for b in boxes[:i]:
            assert _gap(a, b) > 0
    plt.close(figure)


@pytest.mark.parametrize("world", ["fig7", "fig8", "fig9"])
def test_the_clearance_notes_are_clear_of_the_curve(world, request):
    scenario, results = request.getfixturevalue(world)
    for result in results:
        figure = plot_time_series(scenario, result)
        figure.canvas.draw()
        renderer = figure.canvas.get_renderer()
        ax = figure.axes[1]
        curve = ax.lines[0]
        assert len(curve.get_xdata()) == len(result.times)
        points = ax.transData.transform(curve.get_xydata())
        for text in ax.texts + figure.texts:
            box = _extent(text, renderer)
            assert _points_inside(box, points) == 0, text.get_text()
            if text in figure.texts:  # a figure note: outside every panel
                assert not any(box.overlaps(a.get_window_extent(renderer))
                               for a in figure.axes), text.get_text()
        plt.close(figure)
