"""SonarRing: ranges to known walls and circles, computed by hand."""

import math

import numpy as np
import pytest

from drake_adaptive import Box, Circle, SonarParams, SonarRing

ONE_RAY = SonarParams(beam_width_deg=0.0, rays_per_beam=1)
R = ONE_RAY.mount_radius
D_E = ONE_RAY.max_range


def _wall_range(angle_deg, wall_x):
    """One ray from the body edge along the beam (robot at the origin facing
    +u) to the plane u = wall_x; None when it never gets there."""
    phi = -math.radians(angle_deg)  # paper angles are clockwise-positive
    if math.cos(phi) <= 1e-12:
        return None
    return (wall_x - R * math.cos(phi)) / math.cos(phi)


def test_wall_ahead_single_ray():
    wall = Box(center=[0.8, 0.0], size=[0.2, 10.0])  # face at u = 0.7
    sonar = SonarRing(obstacles=[wall], sonar=ONE_RAY)
    ranges = sonar.measure((0.0, 0.0, 0.0))
    expected = []
    for angle in ONE_RAY.angles_deg:
        d = _wall_range(angle, 0.7)
        expected.append(D_E if d is None or d > D_E else d)
    np.testing.assert_allclose(ranges, expected, atol=1e-12)
    # The hand values: ±10° sonars 0.5108 m, ±30° 0.6083 m, others no echo.
    assert ranges[3] == pytest.approx(0.51081, abs=1e-4)
    assert ranges[2] == pytest.approx(0.60833, abs=1e-4)
    assert ranges[0] == ranges[1] == ranges[6] == ranges[7] == D_E


def test_sensor_order_left_is_s1():
    # A wall on the robot's left (+v side) is seen by s1, not s8.
    wall = Box(center=[0.0, 0.6], size=[10.0, 0.2])  # face at v = 0.5
    ranges = SonarRing(obstacles=[wall], sonar=ONE_RAY).measure(
        (0.0, 0.0, 0.0))
    assert ranges[0] == pytest.approx(0.5 - R, abs=1e-12)
    assert ranges[7] == D_E


def test_heading_turns_the_ring():
    wall = Box(center=[0.8, 0.0], size=[0.2, 10.0])
    sonar = SonarRing(obstacles=[wall], sonar=ONE_RAY)
    facing_up = sonar.measure((0.0, 0.0, math.pi / 2))
    # Facing +v the wall at u = 0.7 is on the right: s8 looks straight at it.
    assert facing_up[7] == pytest.approx(0.7 - R, abs=1e-12)
    assert facing_up[0] == D_E
    facing_away = sonar.measure((0.0, 0.0, math.pi))
    np.testing.assert_array_equal(facing_away, np.full(8, D_E))


def test_circle_single_ray():
    disk = Circle(center=[1.0, 0.0], radius=0.3)
    ranges = SonarRing(obstacles=[disk], sonar=ONE_RAY).measure(
        (0.0, 0.0, 0.0))
    # Beams are radial from P: distance along direction φ from the centre to
    # the circle is c·d - sqrt((c·d)² - |c|² + r²), minus the mount radius.
    for i, angle in enumerate(ONE_RAY.angles_deg):
        phi = -math.radians(angle)
        cd = math.cos(phi)
        disc = cd * cd - 1.0 + 0.09
        if disc < 0:
            assert ranges[i] == D_E
            continue
        d = cd - math.sqrt(disc) - R
        assert ranges[i] == pytest.approx(min(d, D_E), abs=1e-12)
    assert ranges[3] == pytest.approx(0.54017, abs=1e-4)


def test_cone_reports_the_nearest_ray():
    cone = SonarParams(beam_width_deg=30.0, rays_per_beam=3)
    wall = Box(center=[0.8, 0.0], size=[0.2, 10.0])
    ranges = SonarRing(obstacles=[wall], sonar=cone).measure((0.0, 0.0, 0.0))
    # s4's rays leave the body at 10° and point at -5°, 10°, 25°; the one at
    # -5° is nearest the wall's normal.
    origin_u = R * math.cos(math.radians(10.0))
    expected = (0.7 - origin_u) / math.cos(math.radians(5.0))
    assert ranges[3] == pytest.approx(expected, abs=1e-12)


def test_ranges_stay_in_zero_to_max_range():
    disk = Circle(center=[0.0, 0.0], radius=1.0)
    inside = SonarRing(obstacles=[disk]).measure((0.1, 0.0, 0.3))
    np.testing.assert_array_equal(inside, np.zeros(8))
    nothing = SonarRing().measure((0.0, 0.0, 0.0))
    np.testing.assert_array_equal(nothing, np.full(8, SonarParams().max_range))


@pytest.mark.parametrize("ring", ["ring16", "laser270"])
def test_any_ring_reads_a_wall_on_each_side_by_hand(ring):
    """A wall ahead and one behind: every beam of the ring reads its
    nearest ray's hand-worked range (16 sonars of three rays, 720 one-ray
    beams), and the ranges port is the ring's width."""
    sonar = SonarParams(max_range=2.0).with_ring(ring)
    walls = [Box(center=[0.8, 0.0], size=[0.2, 20.0]),    # face u = 0.7
             Box(center=[-1.1, 0.0], size=[0.2, 20.0])]   # face u = -1.0
    system = SonarRing(obstacles=walls, sonar=sonar)
    assert system.get_ranges_output_port().size() == len(sonar.angles_deg)
    ranges = system.measure((0.0, 0.0, 0.0))
    half = math.radians(sonar.beam_width_deg) / 2.0 if (
        sonar.rays_per_beam > 1) else 0.0
    spread = np.linspace(-half, half, sonar.rays_per_beam)
    expected = []
    for angle in sonar.angles_deg:
        mount = -math.radians(angle)
        x0 = sonar.mount_radius * math.cos(mount)
        best = sonar.max_range
        for phi in mount + spread:
            c = math.cos(phi)
            face = 0.7 if c > 0 else -1.0
            if abs(c) > 1e-12 and 0.0 <= (face - x0) / c < best:
                best = (face - x0) / c
        expected.append(best)
    np.testing.assert_allclose(ranges, expected, rtol=0, atol=1e-12)
    behind = [i for i, a in enumerate(sonar.angles_deg) if abs(a) > 135.0]
    if ring == "ring16":
        # The rear array sees the wall behind, the front array cannot.
        assert behind and all(ranges[i] < sonar.max_range for i in behind)
