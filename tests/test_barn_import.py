"""The Gazebo importer and the BARN loader, on three vendored BARN worlds."""

import math
import os
import textwrap

import numpy as np
import pytest

from drake_adaptive.worlds.barn import (
    GOAL, START, available_indices, load_barn_scenario,
    reference_path_length, reference_points)
from drake_adaptive.worlds.gazebo import read_world
from drake_adaptive.geometry.obstacles import Box, Circle

DATA = os.path.join(os.path.dirname(__file__), "data", "barn")


def _cylinder_models(path):
    # An independent count: the models named unit_cylinder_N before <state>.
    text = open(path).read()
    return text[:text.index("<state")].count("<model name='unit_cylinder_")


@pytest.mark.parametrize("index", [0, 2, 4])
def test_every_cylinder_once(index):
    path = os.path.join(DATA, f"world_{index}.world")
    obstacles = read_world(path)
    # One obstacle per model: the <state> block (which repeats the poses)
    # and the <visual> geometry add none.
    assert len(obstacles) == _cylinder_models(path)
    assert all(isinstance(o, Circle) and o.radius == 0.075
               for o in obstacles)


def test_known_counts_and_pose():
    assert [len(read_world(os.path.join(DATA, f"world_{k}.world")))
            for k in (0, 2, 4)] == [209, 234, 230]
    first = read_world(os.path.join(DATA, "world_0.world"))[0]
    # unit_cylinder_0 of world 0: <pose frame=''>-0.075 0.075 0 0 0 0</pose>
    assert first.center == pytest.approx([-0.075, 0.075])


def test_walls_on_three_sides():
    # The choice documented in barn.py: the world's own cylinders wall it
    # on three sides; the goal side is open.
    centers = np.array([o.center for o in read_world(
        os.path.join(DATA, "world_2.world"))])
    for u in (-0.075, -4.425):
        rows = centers[np.isclose(centers[:, 0], u)]
        assert len(rows) == 64 and rows[:, 1].max() == pytest.approx(9.525)
    assert np.isclose(centers[:, 1], 0.075).sum() == 30


def test_reference_length():
    points = reference_points(DATA, 0)
    assert points[0] == pytest.approx(START[:2])
    assert points[-1] == pytest.approx(GOAL)
    cells = np.load(os.path.join(DATA, "path_files", "path_0.npy"))
    # The first cell of path_0 is (26, 0): u = 26·0.15 - 0.075 - 4.5.
    assert tuple(cells[0]) == (26, 0)
    assert points[1] == pytest.approx([-0.675, 5.075])
    by_hand = sum(math.dist(p, q) for p, q in zip(points[:-1], points[1:]))
    assert reference_path_length(DATA, 0) == pytest.approx(by_hand)
    assert 10.0 < reference_path_length(DATA, 0) < 14.0


def test_scenario():
    scenario = load_barn_scenario(DATA, 4)
    assert scenario.name == "barn_4"
    assert scenario.starts == [list(START)] and scenario.goal == list(GOAL)
    assert len(scenario.obstacles) == 230
    assert scenario.robot.body_radius == 0.2
    jackal = load_barn_scenario(DATA, 4, body_radius=0.335)
    assert jackal.robot.body_radius == 0.335
    assert jackal.sonar.mount_radius == 0.335
    assert available_indices(DATA) == [0, 2, 4]


def test_body_too_large_is_refused():
    # A body wider than the field cannot start at (-2.25, 3).
    with pytest.raises(ValueError, match="world_0.world"):
        load_barn_scenario(DATA, 0, body_radius=2.5)


def _write(tmp_path, body, name="w.world"):
    path = tmp_path / name
    path.write_text("<sdf version='1.6'><world name='default'>"
                    + textwrap.dedent(body) + "</world></sdf>")
    return path


def _model(name, pose, geometry, link_pose="0 0 0 0 0 0",
           collision_pose="0 0 0 0 0 0", static="1"):
    return (f"<model name='{name}'><static>{static}</static>"
            f"<pose frame=''>{pose}</pose><link name='link'>"
            f"<pose>{link_pose}</pose>"
            f"<collision name='c'><pose>{collision_pose}</pose>"
            f"<geometry>{geometry}</geometry></collision>"
            f"<visual name='v'><geometry><sphere><radius>9</radius></sphere>"
            f"</geometry></visual></link></model>")


def test_poses_compose(tmp_path):
    box = "<box><size>2 1 1</size></box>"
    path = _write(tmp_path, _model(
        "b", "1 0 0.5 0 0 1.5707963267948966", box,
        link_pose="1 0 0 0 0 0", collision_pose="0 0 0 0 0 0.5")
        + _model("flipped", "0 0 0 3.141592653589793 0 0",
                 "<cylinder><radius>0.3</radius><length>1</length>"
                 "</cylinder>", link_pose="0 2 0 0 0 0")
        + "<light name='sun' type='directional'/>"
        + _model("ground", "0 0 0 0 0 0",
                 "<plane><normal>0 0 1</normal></plane>"))
    b, c = read_world(path)
    assert isinstance(b, Box)
    # Model turned 90°: the link's +1 in x lands at +1 in y.
    assert b.center == pytest.approx([1.0, 1.0])
    assert b.angle == pytest.approx(math.pi / 2 + 0.5)
    assert b.size == [2.0, 1.0]
    # Rolled over by π: the link's +2 in y lands at -2.
    assert isinstance(c, Circle) and c.center == pytest.approx([0.0, -2.0])


@pytest.mark.parametrize("body, element", [
    (_model("m", "0 0 0 0 0 0", "<mesh><uri>x.dae</uri></mesh>"),
     "geometry/mesh"),
    (_model("m", "0 0 0 0 0.3 0",
            "<cylinder><radius>1</radius><length>1</length></cylinder>"),
     "collision[@name='c']"),
    (_model("m", "0 0 0 0 0 0",
            "<cylinder><radius>1</radius><length>1</length></cylinder>",
            static="0"), "model[@name='m']"),
    (_model("m", "0 0 zero 0 0 0",
            "<cylinder><radius>1</radius><length>1</length></cylinder>"),
     "model[@name='m']/pose"),
    (_model("m", "0 0 0 0 0 0", "<box><size>1 1</size></box>"),
     "box/size"),
    ("<include><uri>model://x</uri></include>", "world/include"),
])
def test_refusals_name_file_and_element(tmp_path, body, element):
    path = _write(tmp_path, body)
    with pytest.raises(ValueError) as info:
        read_world(path)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(str(path)) and element in message


def test_not_xml(tmp_path):
    path = tmp_path / "bad.world"
    path.write_text("<sdf><world>")
    with pytest.raises(ValueError, match="bad.world: not well-formed"):
        read_world(path)
    with pytest.raises(ValueError, match="missing.world: no such file"):
        read_world(tmp_path / "missing.world")
