"""The scenario loader's one-parse path (issue 10) gives what the old path
gave: Drake's ``yaml_load_typed`` parsing the whole file, then the same
checks. The old path is kept here only, as the reference."""

import glob
import os

import numpy as np
import pytest

from drake_adaptive.worlds import scenario as scenario_module
from drake_adaptive.worlds import validation
from drake_adaptive.worlds.random_worlds import (
    WorldOptions, random_world, write_scenario)
from drake_adaptive.worlds.scenario import (
    Scenario, ScenarioValidationError, load_scenario, obstacle_from_raw)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _load_old(path) -> Scenario:
    """The loader before issue 10's change: the file checked as now, then
    parsed a second time, whole, by Drake's ``yaml_load_typed``."""
    from pydrake.common.yaml import yaml_load_typed
    path = os.fspath(path)
    load_scenario(path)  # The same checks and messages; raises if bad.
    with open(path) as f:
        scenario = yaml_load_typed(schema=Scenario, data=f.read())
    if not scenario.name:
        scenario.name = os.path.splitext(os.path.basename(path))[0]
    validation.validate_scenario(scenario, path)
    return scenario


def _assert_same(path):
    old, new = _load_old(path), load_scenario(path)
    assert new == old
    # repr tells 1 from 1.0 and a Box from a Polygon of the same numbers.
    assert repr(new) == repr(old)
    for a, b in zip(new.obstacles, old.obstacles):
        assert type(a) is type(b)
        for x, y in zip(_leaves(a), _leaves(b)):
            assert type(x) is type(y)


def _leaves(value):
    if isinstance(value, list):
        for item in value:
            yield from _leaves(item)
    elif hasattr(value, "__dataclass_fields__"):
        for name in value.__dataclass_fields__:
            yield from _leaves(getattr(value, name))
    else:
        yield value


PAPER_FILES = sorted(glob.glob(os.path.join(ROOT, "scenarios", "*.yaml")))


def test_there_are_paper_files():
    assert len(PAPER_FILES) >= 4


@pytest.mark.parametrize("path", PAPER_FILES, ids=os.path.basename)
def test_paper_files_load_as_before(path):
    _assert_same(path)


@pytest.mark.parametrize("seed", [0, 7, 123, 4242])
def test_random_world_files_load_as_before(tmp_path, seed):
    world = random_world(seed, WorldOptions())
    _assert_same(write_scenario(world, tmp_path / f"w{seed}.yaml"))


HAND_WRITTEN = """\
name: "naïve: ünïcode # and quotes '\\""
description: |
  Two lines,
  with: a colon.
goal: [3, 5.5]            # integers for floats
starts:
  - [3, 1, 0]
  - [3.0, 1.0e+0, -1.5]
_template: &box {center: [9, 9], size: [1, 2]}
obstacles:
  - {vertices: [[2, 2.2], [4, 2.2], [4, 2.4], [2, 2.4]]}   # untagged: a polygon
  - !Polygon {vertices: [[12, 12], [13, 12], [12.5, 13]]}
  - !Circle {radius: 0.45}                 # centre left out: [0, 0]
  - !Circle {center: [3.0, 2.4], radius: 1}
  - !Box {center: [3.8, 3.9], size: [1.4, 0.3]}   # angle left out
  - !Box {<<: *box, angle: 1}
t_max: 100
workspace: [-1, -1, 20, 20]
robot: {body_radius: 0.2}
planner: {d_s: 0.2}
noise: {seed: 3, range_sigma: 0}
planner_kind: paper
"""


def test_a_file_using_every_feature_loads_as_before(tmp_path):
    path = tmp_path / "features.yaml"
    path.write_text(HAND_WRITTEN, encoding="utf-8")
    _assert_same(path)
    scenario = load_scenario(path)
    assert scenario.obstacles[2].center == [0.0, 0.0]
    assert scenario.obstacles[4].angle == 0.0
    assert type(scenario.obstacles[0]).__name__ == "Polygon"
    assert type(scenario.t_max) is float


def test_a_file_without_obstacles_loads_as_before(tmp_path):
    path = tmp_path / "empty_world.yaml"
    path.write_text("goal: [1, 1]\nstarts: [[0, 0, 0]]\n")
    _assert_same(path)
    assert load_scenario(path).obstacles == []


def test_obstacles_are_new_lists_even_from_one_anchor(tmp_path):
    path = tmp_path / "alias.yaml"
    path.write_text("goal: [1, 1]\nstarts: [[0, 0, 0]]\nobstacles:\n"
                    "  - &c !Circle {center: [5, 5], radius: 1}\n"
                    "  - *c\n")
    a, b = load_scenario(path).obstacles
    assert a == b and a is not b and a.center is not b.center


def test_obstacle_from_raw_converts_as_drake_does():
    box = obstacle_from_raw({"_tag": "!Box", "center": [1, 2.5],
                             "size": [1, 1]})
    assert repr(box) == "Box(center=[1.0, 2.5], size=[1.0, 1.0], angle=0.0)"
    polygon = obstacle_from_raw({"vertices": [[0, 0], [1, 0], [0, 1]]})
    assert repr(polygon) == ("Polygon(vertices=[[0.0, 0.0], [1.0, 0.0], "
                             "[0.0, 1.0]])")


def test_an_unknown_field_type_is_not_guessed(monkeypatch):
    with pytest.raises(TypeError, match="no direct conversion"):
        scenario_module._converter(dict)


def test_a_world_at_the_obstacle_cap_loads(tmp_path):
    """MAX_OBSTACLES (20,000) small circles load from a file (no timing
    here: the times are in ``drake-adaptive bench --large``)."""
    count = validation.MAX_OBSTACLES
    lines = [f"  - !Circle {{center: [{10 + k % 200 * 0.5}, "
             f"{k // 200 * 0.5}], radius: 0.1}}\n" for k in range(count)]
    path = tmp_path / "cap.yaml"
    path.write_text("goal: [3.0, 5.0]\nstarts:\n  - [3.0, 1.0, 1.57]\n"
                    "obstacles:\n" + "".join(lines))
    scenario = load_scenario(path)
    assert len(scenario.obstacles) == count
    assert scenario.obstacles[-1].center == [10 + 199 * 0.5, 99 * 0.5]
    path.write_text(path.read_text() + lines[0])
    with pytest.raises(ScenarioValidationError, match=(
            f"obstacles: {count + 1:,} obstacles, more than the "
            f"{count:,} allowed$")):
        load_scenario(path)


def test_values_are_still_checked_on_the_new_path(tmp_path):
    """The schema pass is skipped after the file's own check_raw, not the
    value pass: the same problems as the full check of Drake's typed
    load."""
    from pydrake.common.yaml import yaml_load_typed
    path = tmp_path / "bad.yaml"
    text = ("goal: [3.0, 5.0]\nstarts: [[3.0, 1.0, 1.57]]\n"
            "obstacles:\n  - !Circle {center: [3, 5], radius: 1}\n"
            "  - !Box {center: [9, 9], size: [-1, 1]}\n")
    path.write_text(text)
    with pytest.raises(ScenarioValidationError) as info:
        load_scenario(path)
    old = yaml_load_typed(schema=Scenario, data=text)
    old.name = "bad"
    expected = validation.check_scenario(old, str(path))
    assert [str(p) for p in info.value.problems] == [
        str(p) for p in expected]
    assert any("obstacles[1].size[0]" in str(p) for p in expected)
    assert any(p.field == "goal" for p in expected)


def _old_polygon_problem(vertices):
    """polygon_problem before it tested blocks of edges (one edge at a time
    against all later ones), kept as the reference."""
    from drake_adaptive.geometry.obstacles import signed_area

    def orientations(a, b, points):
        value = ((b[0] - a[0]) * (points[..., 1] - a[1])
                 - (b[1] - a[1]) * (points[..., 0] - a[0]))
        return np.where(np.abs(value) < 1e-12, 0, np.sign(value))

    def orientations_many(a, b, point):
        value = ((b[:, 0] - a[:, 0]) * (point[1] - a[:, 1])
                 - (b[:, 1] - a[:, 1]) * (point[0] - a[:, 0]))
        return np.where(np.abs(value) < 1e-12, 0, np.sign(value))

    def within(a, b, points):
        return ((np.minimum(a[..., 0], b[..., 0]) - 1e-12 <= points[..., 0])
                & (points[..., 0] <= np.maximum(a[..., 0], b[..., 0]) + 1e-12)
                & (np.minimum(a[..., 1], b[..., 1]) - 1e-12 <= points[..., 1])
                & (points[..., 1] <= np.maximum(a[..., 1], b[..., 1]) + 1e-12))

    n = len(vertices)
    if n < 3:
        return f"a polygon needs at least 3 vertices, got {n}"
    p = np.asarray(vertices, dtype=float)
    q = np.roll(p, -1, axis=0)
    same = np.flatnonzero((p[:, 0] == q[:, 0]) & (p[:, 1] == q[:, 1]))
    if same.size:
        k = int(same[0])
        return f"vertices {k} and {(k + 1) % n} coincide"
    for i in range(n - 2):
        j = np.arange(i + 2, n - 1 if i == 0 else n)
        if j.size == 0:
            continue
        r, s = p[j], q[j]
        o1, o2 = orientations(p[i], q[i], r), orientations(p[i], q[i], s)
        o3 = orientations_many(r, s, p[i])
        o4 = orientations_many(r, s, q[i])
        cross_ = (o1 != o2) & (o3 != o4)
        touch = (((o1 == 0) & within(p[i], q[i], r))
                 | ((o2 == 0) & within(p[i], q[i], s))
                 | ((o3 == 0) & within(r, s, p[i][None, :]))
                 | ((o4 == 0) & within(r, s, q[i][None, :])))
        hit = np.flatnonzero(cross_ | touch)
        if hit.size:
            k = int(j[hit[0]])
            return (f"edges {i} ({i}->{(i + 1) % n}) and {k} "
                    f"({k}->{(k + 1) % n}) cross: the polygon must be "
                    "simple")
    if abs(signed_area(vertices)) < 1e-12:
        return "the polygon has zero area"
    return None


def _polygons(seed):
    """Random polygons: stars (simple), shuffled points (mostly not), grid
    points (touching and collinear edges), sizes 3..300."""
    rng = np.random.default_rng(seed)
    for _ in range(60):
        n = int(rng.choice([3, 4, 5, 8, 17, 40, 120, 300]))
        kind = rng.integers(3)
        if kind == 0:
            angles = np.sort(rng.uniform(0, 2 * np.pi, n))
            radii = rng.uniform(0.5, 2.0, n)
            points = np.c_[radii * np.cos(angles), radii * np.sin(angles)]
        elif kind == 1:
            points = rng.uniform(-1, 1, (n, 2))
        else:
            points = rng.integers(0, 4, (n, 2)).astype(float)
        yield points.tolist()


@pytest.mark.parametrize("seed", range(4))
def test_polygon_problem_by_blocks_is_the_old_answer(seed, monkeypatch):
    """Same message (so the same first pair) as one edge at a time, with
    blocks of several rows and of one row."""
    from drake_adaptive.geometry import obstacles as geometry
    answers = set()
    for vertices in _polygons(seed):
        expected = _old_polygon_problem(vertices)
        answers.add(expected is None)
        assert geometry.polygon_problem(vertices) == expected
        monkeypatch.setattr(geometry, "_PAIR_BLOCK", 7)
        assert geometry.polygon_problem(vertices) == expected
        monkeypatch.undo()
    assert answers == {True, False}  # Both simple and not were tried.


@pytest.mark.parametrize("ring", ["paper8", "ring16", "laser270"])
def test_a_named_ring_from_a_scenario_file_and_from_set(tmp_path, ring):
    """``sonar: {ring: NAME}`` in a file and ``--set sonar.ring=NAME`` give
    the same sensors, the named ring's; the file's other sonar fields are
    kept."""
    from drake_adaptive.params import SonarParams
    from drake_adaptive.worlds.overrides import apply_overrides
    from drake_adaptive.worlds.scenario import Scenario
    path = tmp_path / "ring.yaml"
    from scenario_files import ONE_BOX
    path.write_text(ONE_BOX + "planner_kind: extended\n"
                    f"sonar: {{ring: {ring}, max_range: 2.0}}\n")
    loaded = load_scenario(path)
    want = SonarParams(max_range=2.0).with_ring(ring)
    assert loaded.sonar == want
    original = Scenario(sonar=SonarParams(max_range=2.0))
    changed = apply_overrides(original, [f"sonar.ring={ring}"])
    assert changed.sonar == want
    assert original.sonar == SonarParams(max_range=2.0)  # a copy
    assert len(want.angles_deg) == {"paper8": 8, "ring16": 16,
                                    "laser270": 720}[ring]


def test_paper8_is_exactly_the_default_ring():
    from drake_adaptive.params import SonarParams
    assert SonarParams().with_ring("paper8") == SonarParams()
    laser = SonarParams().with_ring("laser270")
    assert laser.angles_deg[0] == -134.8125 and (
        laser.angles_deg[-1] == 134.8125)
    assert laser.beam_width_deg == 0.375 and laser.rays_per_beam == 1
    ring16 = SonarParams().with_ring("ring16")
    assert ring16.angles_deg[:8] == SonarParams().angles_deg
    assert ring16.angles_deg[8:] == [90.0, 130.0, 150.0, 170.0, -170.0,
                                     -150.0, -130.0, -90.0]


def test_a_bad_ring_setting_is_one_line():
    from drake_adaptive.worlds.overrides import OverrideError, apply_overrides
    from drake_adaptive.worlds.scenario import Scenario
    for bad, words in (("sonar.ring=laser360", "unknown sonar ring"),
                       ("sonar.ring=3", "expected a name")):
        with pytest.raises(OverrideError) as info:
            apply_overrides(Scenario(), [bad])
        assert words in str(info.value) and "\n" not in str(info.value)
