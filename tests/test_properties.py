"""Invariants as properties over random inputs (hypothesis)."""

import math

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_adaptive.systems.controller import PIController
from drake_adaptive.geometry.obstacles import Circle, ObstacleField, Polygon
from drake_adaptive.mode import Mode
from drake_adaptive.params import PlannerParams, RobotParams, SonarParams
from drake_adaptive.planners.paper import (
    AdaptivePathPlanner, PlannerMemory, clean_ranges, plan_step)
from drake_adaptive.systems.plant import integrate_arc
from drake_adaptive.systems.sonar import SonarGeometry, SonarRing

PROPERTY = settings(max_examples=150, deadline=None)
SLOW_PROPERTY = settings(max_examples=40, deadline=None,
                         suppress_health_check=[HealthCheck.filter_too_much,
                                                HealthCheck.too_slow])

coordinate = st.floats(-20.0, 20.0)
angle = st.floats(-4 * math.pi, 4 * math.pi)
pose = st.tuples(coordinate, coordinate, angle)
any_float = st.floats(allow_nan=True, allow_infinity=True)
reading = st.one_of(st.floats(-1.0, 2.0), any_float,
                    st.sampled_from([0.0, 0.65, math.nan, math.inf,
                                     -math.inf, -0.0]))
ranges = st.lists(reading, min_size=8, max_size=8)
memory = st.builds(
    PlannerMemory, mode=st.sampled_from(list(Mode)),
    t_r=st.sampled_from([0, 1]),
    d_min=st.one_of(st.floats(0.0, 40.0), st.just(math.inf)),
    rotated=st.floats(0.0, 7.0), last_theta=angle,
    d_hit=st.one_of(st.floats(0.0, 40.0), st.just(math.inf)))


@PROPERTY
@given(mode=st.sampled_from(list(Mode)), pose=pose,
       reference=st.tuples(coordinate, coordinate),
       integrals=st.tuples(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3)),
       v_max=st.floats(0.05, 2.0))
def test_wheel_commands_never_exceed_v_max(mode, pose, reference, integrals,
                                           v_max):
    controller = PIController(robot=RobotParams(v_max=v_max))
    v_r, v_l, _ = controller.command(mode, pose, reference, integrals)
    assert math.isfinite(v_r) and math.isfinite(v_l)
    assert abs(v_r) <= v_max * (1 + 1e-12) and abs(v_l) <= v_max * (
        1 + 1e-12)


@PROPERTY
@given(memory=memory, pose=pose, ranges=ranges,
       goal=st.tuples(coordinate, coordinate))
def test_planner_outputs_are_finite_and_d_n_from_the_robot(memory, pose,
                                                           ranges, goal):
    params, sonar = PlannerParams(), SonarParams()
    new, reference = plan_step(memory, pose, ranges, goal, params=params,
                               sonar=sonar)
    assert all(math.isfinite(x) for x in reference)
    assert new.t_r in (0, 1)
    distance = math.hypot(reference[0] - pose[0], reference[1] - pose[1])
    if new.mode in (Mode.MOTION_TRACKING, Mode.OBSTACLE_AVOIDANCE):
        assert math.isclose(distance, params.d_n, rel_tol=1e-9,
                            abs_tol=1e-12)
    else:
        assert distance == 0.0


@PROPERTY
@given(ranges=ranges)
def test_bad_readings_are_cleaned_into_the_sonar_range(ranges):
    d_e = 0.65
    cleaned = clean_ranges(ranges, d_e)
    for raw, r in zip(ranges, cleaned):
        assert 0.0 <= r <= d_e
        if math.isnan(raw) or raw >= d_e:
            assert r == d_e  # No echo.
        elif raw <= 0.0:
            assert r == 0.0  # Clamped: an echo at the body edge.
        else:
            assert r == raw


def _planner_after_one_step(pose_value, ranges_value):
    builder = DiagramBuilder()
    planner = builder.AddSystem(AdaptivePathPlanner())
    for port, value in ((planner.get_pose_input_port(), pose_value),
                        (planner.get_ranges_input_port(), ranges_value),
                        (planner.get_goal_input_port(), [3.0, 3.0])):
        source = builder.AddSystem(ConstantVectorSource(value))
        builder.Connect(source.get_output_port(), port)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.Initialize()
    status = simulator.AdvanceTo(0.25)
    context = planner.GetMyContextFromRoot(simulator.get_context())
    return (status, planner.get_reference_output_port().Eval(context),
            planner.get_mode_output_port().Eval(context))


def test_planner_system_with_bad_ranges_keeps_running():
    status, reference, mode = _planner_after_one_step(
        [1.0, 1.0, 0.0], [math.nan, -1.0, math.inf, 9.0, -math.inf, 0.3,
                          math.nan, 0.65])
    assert status.succeeded()
    assert np.isfinite(reference).all() and np.isfinite(mode).all()
    # An echo at 0 (the clamped -1 and -inf) is an obstacle at the body:
    # the planner avoids it, one step d_n away.
    assert mode[0] == int(Mode.OBSTACLE_AVOIDANCE)
    assert math.isclose(math.hypot(reference[0] - 1.0, reference[1] - 1.0),
                        PlannerParams().d_n)


def test_planner_system_stops_the_run_on_a_nan_pose():
    status, reference, mode = _planner_after_one_step(
        [1.0, math.nan, 0.0], [0.65] * 8)
    assert not status.succeeded()
    assert "pose input is not finite" in status.message()
    assert status.return_time() == 0.0
    assert np.isfinite(reference).all() and np.isfinite(mode).all()


# --- Sonar against a brute-force cast -------------------------------------

def _star_polygon(draw, center, size):
    count = draw(st.integers(3, 7))
    angles = sorted(draw(st.lists(st.floats(0.0, 2 * math.pi), min_size=count,
                                  max_size=count, unique=True)))
    gaps = np.diff(angles + [angles[0] + 2 * math.pi])
    assume(gaps.min() > 0.2 and gaps.max() < math.pi)
    radii = draw(st.lists(st.floats(0.3 * size, size), min_size=count,
                          max_size=count))
    return Polygon(vertices=[[center[0] + r * math.cos(a),
                              center[1] + r * math.sin(a)]
                             for a, r in zip(angles, radii)])


@st.composite
def world(draw):
    obstacles = []
    for _ in range(draw(st.integers(1, 4))):
        bearing = draw(st.floats(-math.pi, math.pi))
        distance = draw(st.floats(0.45, 1.2))
        center = (distance * math.cos(bearing), distance * math.sin(bearing))
        size = draw(st.floats(0.02, 0.35))
        if draw(st.booleans()):
            obstacles.append(Circle(center=list(center), radius=size))
        else:
            obstacles.append(_star_polygon(draw, center, size))
    theta = draw(st.floats(-math.pi, math.pi))
    return obstacles, (0.0, 0.0, theta)


def _brute_force_beams(field, sonar, pose, step=5e-4):
    """Marches every ray in steps of ``step`` and takes the first sample
    inside an obstacle; per beam, the nearest of its rays."""
    geometry = SonarGeometry(sonar)
    origins, directions = geometry.rays(pose)
    s = np.arange(0.0, sonar.max_range + step / 2, step)
    points = origins[:, None, :] + s[None, :, None] * directions[:, None, :]
    inside = field.signed_distances(points.reshape(-1, 2)).reshape(
        len(origins), len(s)) <= 0.0
    first = np.where(inside.any(axis=1), s[inside.argmax(axis=1)],
                     sonar.max_range)
    return geometry.beam_ranges(first), origins, directions, geometry


@SLOW_PROPERTY
@given(world=world())
def test_sonar_agrees_with_a_brute_force_cast(world):
    obstacles, pose = world
    sonar = SonarParams()
    field = ObstacleField(obstacles)
    # The sonars sit on the body edge: keep the body clear of obstacles.
    assume(field.signed_distance(pose[:2]) > sonar.mount_radius + 1e-3)
    ring = SonarRing(obstacles=obstacles, sonar=sonar)
    measured = ring.measure(pose)
    assert ((0.0 <= measured) & (measured <= sonar.max_range)).all()
    brute, origins, directions, geometry = _brute_force_beams(
        field, sonar, pose)
    step = 5e-4
    for i, (r, b) in enumerate(zip(measured, brute)):
        # Never farther than what brute force hits.
        assert r <= b + 1e-9, (i, r, b)
        if r >= b - step - 1e-9:
            continue
        # Nearer than brute force saw: only a grazing ray that the marching
        # stepped over, whose hit point must lie on an obstacle boundary.
        rays = slice(i * geometry.rays_per_beam,
                     (i + 1) * geometry.rays_per_beam)
        hits = origins[rays] + r * directions[rays]
        assert np.abs(field.signed_distances(hits)).min() < 1e-7, (i, r, b)


# --- The plant's exact arc against eq. (2) integrated finely -------------

def _rk4(pose, v_r, v_l, b, duration, steps=500):
    def f(x):
        speed = 0.5 * (v_r + v_l)
        return np.array([speed * math.cos(x[2]), speed * math.sin(x[2]),
                         (v_r - v_l) / (2 * b)])

    x, h = np.array(pose, dtype=float), duration / steps
    for _ in range(steps):
        k1 = f(x)
        k2 = f(x + h / 2 * k1)
        k3 = f(x + h / 2 * k2)
        k4 = f(x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


@settings(max_examples=60, deadline=None)
@given(pose=pose, v_r=st.floats(-0.4, 0.4), v_l=st.floats(-0.4, 0.4),
       b=st.floats(0.05, 0.5), duration=st.floats(0.01, 2.0),
       equal=st.booleans())
def test_plant_arc_matches_integrated_eq_2(pose, v_r, v_l, b, duration,
                                           equal):
    if equal:
        v_l = v_r  # Exercise the straight-line branch too.
    exact = integrate_arc(pose, v_r, v_l, b, duration)
    assert np.allclose(exact, _rk4(pose, v_r, v_l, b, duration), rtol=0,
                       atol=1e-9)
