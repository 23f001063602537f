"""The Meshcat replay and its self-contained HTML file."""

import math
import os
import types

import numpy as np
import pytest
from pydrake.geometry import Meshcat

from drake_adaptive import load_scenario, simulate
from drake_adaptive.mode import Mode
from drake_adaptive.viz import animation as animation_module
from drake_adaptive.viz.animation import (
    RANGE_BINS, ROOT, _bin_of, _path_pieces, replay, write_html)
from drake_adaptive.viz.style import ECHO_COLOR, MODE_COLORS
from drake_adaptive.geometry.obstacles import triangulate

from chromium import check_in_chromium, find_chromium
from conftest import SCENARIOS


def _area(points):
    x, y = np.asarray(points, dtype=float).T
    return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


@pytest.mark.parametrize("vertices", [
    [[3.7, 3.7], [4.5, 3.7], [4.5, 4.4], [4.3, 4.4], [4.3, 3.9], [3.7, 3.9]],
    [[0, 0], [0, 1], [1, 1], [1, 0]],  # clockwise
    [[1.2, 4.0], [1.8, 3.9], [2.0, 4.4], [1.6, 4.8], [1.1, 4.5]],
])
def test_triangulation_covers_the_polygon(vertices):
    triangles = triangulate(vertices)
    assert len(triangles) == len(vertices) - 2
    points = np.asarray(vertices, dtype=float)
    assert sum(_area(points[list(t)]) for t in triangles) == pytest.approx(
        _area(points))


def test_range_bins():
    assert _bin_of(0.65, 0.65) == RANGE_BINS  # no echo
    assert _bin_of(0.0, 0.65) == 0
    assert _bin_of(0.649, 0.65) == RANGE_BINS - 1


@pytest.fixture(scope="module")
def run():
    scenario = load_scenario(SCENARIOS / "fig8_u_shapes.yaml")
    return scenario, simulate(scenario, 0)


def test_path_pieces_follow_the_modes(run):
    _, result = run
    pieces = _path_pieces(result, 20)
    assert pieces[0][0] == 0 and pieces[-1][1] == len(result.modes) - 1
    assert all(a[1] == b[0] for a, b in zip(pieces, pieces[1:]))
    kinds = {kind for *_, kind in pieces}
    assert {"tracking", "avoidance", "self-rotation"} <= kinds


@pytest.fixture(scope="module")
def html(run, tmp_path_factory):
    scenario, result = run
    path = tmp_path_factory.mktemp("animation") / "run.html"
    meshcat = Meshcat(port=0)
    animation = replay(meshcat, scenario, result, speed=10.0)
    # The whole run, at 10x and 30 frames a second.
    assert animation.frames_per_second() == 30.0
    write_html(scenario, result, str(path), meshcat=meshcat)
    return path


def test_html_is_self_contained(html):
    text = html.read_text()
    assert os.path.getsize(html) > 1_000_000
    assert text.startswith("<!DOCTYPE html>")
    # Nothing to fetch: the viewer's script and the scene are inline.
    assert "<script src=" not in text and "<link " not in text


@pytest.mark.skipif(find_chromium() is None,
                    reason="no Chromium (Debian: apt-get install chromium)")
def test_html_opens_in_headless_chromium(html):
    report = check_in_chromium(str(html))
    assert report["errors"] == []
    assert report["canvases"] >= 1
    assert report["ok"], report
    # The readout runs: its replay time moves on while the page plays, and
    # names a mode. (How far it gets in the page's few seconds depends on
    # how many frames the machine renders, so the test asks that it moves,
    # not how fast: speed is not a test's business.)
    assert report["readout"].startswith("t = "), report["readout"]
    times = [float(r.split()[2]) for r in report["readouts"]
             if r.startswith("t = ")]
    assert len(times) >= 2 and times[-1] > times[0], report["readouts"]
    assert any(f"mode: {m}" in report["readout"] for m in (
        "motion tracking", "obstacle avoidance", "self-rotation"))
    assert "obstacle avoidance" in report["legend"]


@pytest.mark.skipif(find_chromium() is None,
                    reason="no Chromium (Debian: apt-get install chromium)")
def test_chromium_check_catches_script_errors(tmp_path):
    page = tmp_path / "broken.html"
    page.write_text("<!DOCTYPE html><html><head></head><body>"
                    "<script>throw new Error('boom');</script></body></html>")
    report = check_in_chromium(str(page), virtual_time_ms=1000)
    assert any("boom" in e for e in report["errors"]), report
    assert not report["ok"]


class _RecordingMeshcat:
    """A live Meshcat that also keeps every triangle mesh it was given."""

    def __init__(self):
        self._meshcat = Meshcat(port=0)
        self.meshes = {}

    def SetTriangleMesh(self, path, vertices, faces, rgba, *args, **kw):
        self.meshes[path] = (np.array(vertices), rgba)
        return self._meshcat.SetTriangleMesh(path, vertices, faces, rgba,
                                             *args, **kw)

    def __getattr__(self, name):
        return getattr(self._meshcat, name)


def _standing_run(pose, n=5):
    return types.SimpleNamespace(
        scenario="test", start_index=0, start=list(pose), outcome="timeout",
        sim_time=0.1 * (n - 1), times=np.arange(n) * 0.1,
        poses=np.tile(pose, (n, 1)),
        modes=np.full(n, int(Mode.MOTION_TRACKING)),
        ranges=np.full((n, 8), 0.3), wheel_velocities=np.zeros((n, 2)))


def test_replay_draws_s1_on_the_robots_left(monkeypatch):
    # A robot heading +y: its left is -x. Where the replay's s1 beam ends up
    # in the world is its body-frame mesh moved by the transform the
    # animation gives the robot.
    transforms = {}

    class RecordingAnimation(animation_module.MeshcatAnimation):
        def SetTransform(self, frame, path, X):
            transforms.setdefault(path, X)
            return super().SetTransform(frame, path, X)

    monkeypatch.setattr(animation_module, "MeshcatAnimation",
                        RecordingAnimation)
    scenario = load_scenario(SCENARIOS / "fig8_u_shapes.yaml")
    pose = np.array([1.0, 2.0, math.pi / 2])
    meshcat = _RecordingMeshcat()
    replay(meshcat, scenario, _standing_run(pose))
    X_WB = transforms[f"{ROOT}/robot"]
    for sensor, direction in (("s1", (-1.0, 0.0)), ("s8", (1.0, 0.0))):
        vertices, rgba = meshcat.meshes[f"{ROOT}/robot/sonar/{sensor}/3"]
        world = X_WB.multiply(vertices)[:2] - pose[:2, None]
        far = world[:, np.argmax(np.hypot(*world))]
        # The beam's far end lies along `direction` from the robot.
        assert np.dot(far, direction) > 0.4, (sensor, far)
        assert abs(far[0] * direction[1] - far[1] * direction[0]) < 0.05
    # Echo rays are purple-ish, not the avoidance colour.
    _, rgba = meshcat.meshes[f"{ROOT}/robot/sonar/s1/0"]
    echo = animation_module._rgba(ECHO_COLOR)
    avoid = animation_module._rgba(MODE_COLORS["avoidance"])
    assert abs(rgba.r() - echo.r()) + abs(rgba.b() - echo.b()) < 0.1
    assert abs(rgba.b() - avoid.b()) > 0.5


def test_html_has_a_legend_and_a_time_and_mode_readout(html):
    text = html.read_text()
    assert 'id="da-legend"' in text and 'id="da-readout"' in text
    for words in ("motion tracking", "obstacle avoidance", "self-rotation",
                  "sonar echo", "S1 (3, 1)"):
        assert words in text


def test_animate_does_not_log_meshcats_server(tmp_path, capfd, caplog):
    # The replay goes to a file: Meshcat's "listening for connections at
    # http://..." would send the reader to a server that is about to close.
    from drake_adaptive.cli import main
    caplog.set_level("INFO", logger="drake")
    out = tmp_path / "run.html"
    assert main(["animate", str(SCENARIOS / "fig7_four_squares.yaml"),
                 "-o", str(out), "--t-max", "5", "--quiet"]) == 0
    printed = capfd.readouterr()
    assert "listening" not in printed.out + printed.err
    assert not [r for r in caplog.records if "listening" in r.getMessage()]
    assert out.stat().st_size > 1_000_000
    # The logger is as it was: a Meshcat made afterwards still says where.
    Meshcat(port=0)
    assert any("listening" in r.getMessage() for r in caplog.records)


def test_simulate_meshcat_keeps_serving_until_ctrl_c():
    # A run that times out (t_max 3 s): the viewing session still exits
    # 0; the view answers after the run, and the URL is said once.
    import re
    import signal
    import subprocess
    import sys
    import urllib.request
    proc = subprocess.Popen(
        [sys.executable, "-m", "drake_adaptive.cli", "simulate",
         str(SCENARIOS / "fig7_four_squares.yaml"), "--start", "1",
         "--t-max", "3", "--meshcat", "--realtime-rate", "0", "--quiet"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        err = []
        while not any("still serving" in line for line in err):
            line = proc.stderr.readline()
            assert line, "simulate ended without serving: " + "".join(err)
            err.append(line)
        assert proc.poll() is None  # Still there after its run.
        # The URL said once, Drake's own INFO line filtered.
        (url,) = re.findall(r"http://\S+", "".join(err))
        with urllib.request.urlopen(url, timeout=30) as page:
            assert page.status == 200
        proc.send_signal(signal.SIGINT)
        out, rest = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    err = "".join(err) + rest
    assert proc.returncode in (0, 130), err
    assert "timeout" in out  # The run did not reach; the status is 0.
    assert proc.returncode == 0
    assert "Traceback" not in err and "INFO" not in err
    assert "listening for connections" not in err
    assert err.count("http://") == 1


def test_simulate_meshcat_runs_at_real_time_by_default():
    from drake_adaptive.cli import build_parser
    from drake_adaptive.cli.runs import _run_options
    parse = build_parser().parse_args
    options = _run_options(parse(["simulate", "--meshcat"]))
    assert options["simulator_config"].target_realtime_rate == 1.0
    options = _run_options(parse(["simulate", "--meshcat",
                                  "--realtime-rate", "0"]))
    assert options["simulator_config"].target_realtime_rate == 0.0
    assert "simulator_config" not in _run_options(parse(["simulate"]))
