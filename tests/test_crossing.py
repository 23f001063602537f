"""The crossing benchmark's world: robots on a circle, goals at the
antipodes, each robot's SceneGraph sonar seeing the others."""

import math

import pytest
from pydrake.systems.analysis import Simulator

from drake_adaptive.benchmarks.crossing import Crossing, build_crossing, crossings


@pytest.mark.parametrize("n", [2, 3, 6])
def test_starts_on_circle_goals_antipodes(n):
    for rotation in range(3):
        pairs = Crossing(robots=n, rotation=rotation,
                         rotations=3).starts_and_goals()
        assert len(pairs) == n
        for (u, v, theta), goal in pairs:
            assert math.hypot(u, v) == pytest.approx(2.0)
            assert goal == pytest.approx([-u, -v])
            # Facing the centre.
            assert math.cos(theta) * -u + math.sin(theta) * -v == \
                pytest.approx(2.0)


def test_rotations_differ_and_stay_within_one_sector():
    first = [Crossing(robots=4, rotation=k, rotations=3).starts_and_goals()
             [0][0] for k in range(3)]
    angles = [math.atan2(s[1], s[0]) for s in first]
    assert angles == pytest.approx([0.0, math.pi / 6, math.pi / 3])
    assert len(crossings(range(2, 7), 3)) == 15


def test_robots_sense_each_other():
    # Two robots 1 m apart, facing each other: 0.6 m between the body
    # edges, inside the 0.65 m sonar range; the two front sonars (±10°)
    # of each see the other.
    crossing = Crossing(robots=2, radius=0.5)
    diagram, robots = build_crossing(crossing)
    assert diagram.get_name() == "crossing_2r_0of1"
    assert len(robots) == 2
    simulator = Simulator(diagram)
    simulator.AdvanceTo(0.1)
    context = simulator.get_context()
    for robot in robots:
        ranges = robot.ranges.Eval(
            robot.diagram.GetMyContextFromRoot(context))
        assert ranges[3] == pytest.approx(0.6, abs=0.01)
        assert ranges[4] == pytest.approx(0.6, abs=0.01)
        assert ranges[0] > 0.64 and ranges[7] > 0.64


def test_bad_crossing():
    with pytest.raises(ValueError, match="rotation"):
        Crossing(robots=3, rotation=3, rotations=3).starts_and_goals()


def test_two_robot_crossing_is_judged():
    from drake_adaptive.benchmarks.crossing import crossing_summary, run_crossing
    rows = run_crossing(2, 0, 1, "paper")
    assert [r.world for r in rows] == ["crossing_2r_0of1/r0",
                                       "crossing_2r_0of1/r1"]
    assert all(r.outcome != "error" for r in rows), rows[0].reason
    summary = crossing_summary(rows)
    assert summary["crossings"] == 1
    for row in rows:
        # Contact is a collision; without one the bodies stayed apart.
        assert (row.outcome == "collision") == (row.min_clearance < 0.0)
        assert row.reference_length == pytest.approx(3.95)
