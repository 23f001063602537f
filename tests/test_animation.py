"""The Meshcat replay and its self-contained HTML file."""

import os

import numpy as np
import pytest
from pydrake.geometry import Meshcat

from drake_adaptive import load_scenario, simulate
from drake_adaptive.worlds.geometry import triangulate
from drake_adaptive.viz.animation import (
    RANGE_BINS, _bin_of, _path_pieces, check_in_chromium, find_chromium,
    replay, write_html)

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


@pytest.mark.skipif(find_chromium() is None,
                    reason="no Chromium (Debian: apt-get install chromium)")
def test_chromium_check_catches_script_errors(tmp_path):
    page = tmp_path / "broken.html"
    page.write_text("<!DOCTYPE html><html><head></head><body>"
                    "<script>throw new Error('boom');</script></body></html>")
    report = check_in_chromium(str(page), virtual_time_ms=1000)
    assert any("boom" in e for e in report["errors"]), report
    assert not report["ok"]
