"""The stopping rule's compiled loops (``planners/_room``) are the Python
rules they replaced, bit for bit: the references below are the code of
``free_distance``, ``paced_step``'s fan and ``unseen_echoes`` as it ran in
Python and NumPy up to 23 Dec 2026, kept here as the specification; then
the edges random cases do not reach."""

import math

import numpy as np
import pytest

from drake_adaptive.params import SonarParams, wrap_angle
from drake_adaptive.planners import extended
from drake_adaptive.planners._follow import beam_covering
from drake_adaptive.planners.extended import free_distance, unseen_echoes
from drake_adaptive.systems.beams import body_beam_angles, world_beam_angles


def _free_reference(pose, ranges, direction, sonar, body, remembered=(),
                    spread=0.0):
    if beam_covering(wrap_angle(direction - pose[2]), sonar) is None:
        return 0.0
    ux, uy = math.cos(direction), math.sin(direction)
    half = math.radians(sonar.beam_width_deg) / 2.0
    free = max_range = sonar.max_range
    reach = body + spread
    for x, y in remembered:
        fx, fy = x - pose[0], y - pose[1]
        along, across = fx * ux + fy * uy, abs(fx * uy - fy * ux)
        if along > 0.0 and across < reach:
            free = min(free, along - math.sqrt(reach * reach
                                               - across * across))
    theta, mount = pose[2], sonar.mount_radius
    for body_angle, r in zip(body_beam_angles(sonar).tolist(), ranges):
        if r >= max_range:
            continue
        beam = theta + body_angle
        reach = mount + r
        nearest = beam + max(-half, min(half, wrap_angle(direction - beam)))
        for a in (beam - half, beam, beam + half, nearest):
            fx, fy = reach * math.cos(a), reach * math.sin(a)
            along, across = fx * ux + fy * uy, abs(fx * uy - fy * ux)
            if along > 0.0 and across < body:
                free = min(free, along - math.sqrt(body * body
                                                   - across * across))
    return max(0.0, free)


def _unseen_reference(pose, points, sonar, reach):
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    points = points[np.hypot(points[:, 0] - pose[0],
                             points[:, 1] - pose[1]) <= reach]
    if not len(points):
        return ()
    half = math.radians(sonar.beam_width_deg) / 2.0
    angles = world_beam_angles(pose[2], sonar)
    # The C library's trigonometry, as the kernels use (NumPy's was the
    # same on this project's machines; one built with SVML for AVX-512 may
    # differ in the last bit, see planners/_room).
    cos = np.array([math.cos(a) for a in angles])
    sin = np.array([math.sin(a) for a in angles])
    dx = points[:, :1] - (pose[0] + sonar.mount_radius * cos)
    dy = points[:, 1:] - (pose[1] + sonar.mount_radius * sin)
    atan2 = np.vectorize(math.atan2)
    off = np.abs((atan2(dy, dx) - angles + math.pi) % (2.0 * math.pi)
                 - math.pi)
    seen = ((np.hypot(dx, dy) <= sonar.max_range) & (off <= half)).any(
        axis=1)
    return tuple((float(x), float(y)) for x, y in points[~seen])


SONARS = [SonarParams(), SonarParams(mount_radius=0.335),
          SonarParams(beam_width_deg=20.0, max_range=1.0),
          SonarParams().with_ring("ring16"),
          SonarParams(max_range=1.5).with_ring("laser270")]
"""The paper's ring and two variants, then two other rings: the kernels
look only at the beams near a point's bearing (``_room.beams_near``),
and on the laser's 720 beams that is a few of them."""


def _case(rng, sonar):
    pose = (rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-4, 4))
    ranges = [sonar.max_range if rng.random() < 0.4
              else rng.uniform(0.0, sonar.max_range)
              for _ in sonar.angles_deg]
    points = [(pose[0] + rng.uniform(-1, 1), pose[1] + rng.uniform(-1, 1))
              for _ in range(rng.integers(0, 12))]
    return pose, ranges, points


@pytest.mark.parametrize("sonar", SONARS)
def test_free_distance_is_the_python_rule_bit_for_bit(sonar):
    rng = np.random.default_rng(7)
    nonzero = 0
    for _ in range(400):
        pose, ranges, points = _case(rng, sonar)
        direction = pose[2] + rng.uniform(-math.pi, math.pi)
        body, spread = rng.choice([0.2, 0.335]), rng.choice([0.0, 0.035])
        got = free_distance(pose, ranges, direction, sonar, body, points,
                            spread)
        want = _free_reference(pose, ranges, direction, sonar, body,
                               points, spread)
        assert got == want, (pose, ranges, direction, points)
        nonzero += 0.0 < want < sonar.max_range
    # The cases reach every branch: echoes in the way, not, unseen.
    assert nonzero > 50


@pytest.mark.parametrize("sonar", SONARS)
def test_the_fan_is_the_least_of_its_directions(sonar):
    """paced_step's fan, as its Python loop took it."""
    rng = np.random.default_rng(11)
    for _ in range(200):
        pose, ranges, points = _case(rng, sonar)
        low, high = sorted((0.0, rng.uniform(-1.5, 1.5)))
        count = 1 + int((high - low) / math.radians(15.0))
        want = min(_free_reference(pose, ranges,
                                   pose[2] + low + (high - low) * k / count,
                                   sonar, 0.2, points)
                   for k in range(count + 1))
        got = extended._room.least_free(
            pose[0], pose[1], pose[2], low, high, count,
            *extended._ring_args(ranges, sonar), 0.2,
            np.asarray(points, dtype=float).reshape(-1, 2), 0.0)
        assert got == want


@pytest.mark.parametrize("sonar", SONARS)
def test_unseen_echoes_are_the_numpy_rule_bit_for_bit(sonar):
    rng = np.random.default_rng(3)
    blind = 0
    for _ in range(300):
        pose, _, points = _case(rng, sonar)
        reach = rng.uniform(0.3, 1.2)
        got = unseen_echoes(pose, points, sonar, reach)
        assert got == _unseen_reference(pose, points, sonar, reach)
        blind += len(got)
    assert blind > 100


def test_the_planners_blind_echoes_are_those_nearer_than_reach():
    """The step's lookup keeps points strictly nearer than its reach (the
    map's cells were first cut at < reach, then tested at <= reach)."""
    sonar = SonarParams()
    pose = (0.0, 0.0, 0.0)
    behind = [(-0.5, 0.0), (-0.3, 0.0)]
    assert len(extended._blind_array(pose, behind, sonar, 0.5,
                                     strict=False)) == 2
    assert extended._blind_array(pose, behind, sonar, 0.5,
                                 strict=True).tolist() == [[-0.3, 0.0]]


def _outer_edge(sonar):
    """A body direction just past a cone's edge that no other cone holds
    (the gap beside it), and the half-width of the cones."""
    half = math.radians(sonar.beam_width_deg) / 2.0
    angles = body_beam_angles(sonar).tolist()
    for a in angles:
        edge = a + half
        if all(abs(wrap_angle(edge - b)) > half + 1e-6
               for b in angles if b != a):
            return edge, half
    raise AssertionError("no cone edge beside a gap")


def test_a_direction_on_a_cones_edge_is_seen_within_its_tolerance():
    """beam_covering's 1e-9 rad: a direction 0.5 nrad past a cone's edge
    is still in it, one 0.1 µrad past (in the gap beside it) is not."""
    sonar = SonarParams()
    edge, _ = _outer_edge(sonar)
    free = [sonar.max_range] * 8
    pose = (0.0, 0.0, 0.0)
    assert free_distance(pose, free, edge + 5e-10, sonar, 0.2) == (
        sonar.max_range)
    assert free_distance(pose, free, edge + 1e-7, sonar, 0.2) == 0.0


def test_an_echo_straight_abeam_is_not_in_the_way():
    """A remembered echo at the body's side (along = 0 exactly) does not
    stop a body moving ahead; one a hair ahead does."""
    sonar = SonarParams()
    free = [sonar.max_range] * 8
    pose = (0.0, 0.0, 0.0)
    assert free_distance(pose, free, 0.0, sonar, 0.2, [(0.0, 0.1)]) == (
        sonar.max_range)
    assert free_distance(pose, free, 0.0, sonar, 0.2, [(1e-6, 0.1)]) == 0.0


def test_a_nan_point_is_no_blind_echo():
    sonar = SonarParams()
    assert unseen_echoes((0.0, 0.0, 0.0), [(math.nan, 0.0)], sonar,
                         1.0) == ()
    assert len(extended._blind_array((0.0, 0.0, 0.0), [(math.nan, 0.0)],
                                     sonar, 1.0, strict=True)) == 0


def test_ranges_must_match_the_ring():
    """The kernels read one range a sonar: a short list is refused, not
    read past its end."""
    sonar = SonarParams()
    with pytest.raises(ValueError, match="5 ranges for a ring of 8"):
        free_distance((0.0, 0.0, 0.0), [0.3] * 5, 0.0, sonar, 0.2)
    from drake_adaptive.planners._echo_map import EchoMap
    with pytest.raises(ValueError, match="5 ranges for a ring of 8"):
        EchoMap().with_echoes((0.0, 0.0, 0.0), [0.3] * 5, sonar)
