"""SceneGraphSonarRing against SonarRing on the paper worlds, and its
tolerance, iteration cap, grazing rays, shapes and self-exclusion."""

import math

import numpy as np
import pytest
from pydrake.geometry import (
    Box as BoxShape, Capsule, GeometryInstance, ProximityProperties,
    SceneGraph, Sphere)
from pydrake.math import RigidTransform
from pydrake.systems.framework import DiagramBuilder

from drake_adaptive import (
    Box, RobotBodyGeometry, SceneGraphSonarRing, SonarParams, SonarRing,
    load_scenario, simulate)

from conftest import PAPER, SCENARIOS
from scene_query import world_query

AGREEMENT = 1e-4
"""Stated agreement (m) with SonarRing on the paper worlds, at the default
tolerance 1e-5 m (measured worst: 3.7e-5 m, at a disk met obliquely)."""


@pytest.mark.parametrize("name", PAPER)
def test_agrees_with_sonar_ring_along_the_paper_runs(name):
    scenario = load_scenario(SCENARIOS / f"{name}.yaml")
    query = world_query(scenario=scenario)
    analytic = SonarRing(obstacles=scenario.obstacles, sonar=scenario.sonar)
    traced = SceneGraphSonarRing(sonar=scenario.sonar)
    poses = np.vstack([simulate(scenario, k).poses[::3]
                       for k in range(len(scenario.starts))])
    expected = np.array([analytic.measure(p) for p in poses])
    got = np.array([traced.measure(query, p) for p in poses])
    # The runs follow walls at d_s, so many beams echo.
    assert (expected < scenario.sonar.max_range).mean() > 0.1
    np.testing.assert_allclose(got, expected, rtol=0, atol=AGREEMENT)
    # Sphere tracing stops short of a surface, never past it.
    assert (got <= expected + 1e-12).all()


def test_reads_max_range_in_the_open_and_zero_inside():
    query = world_query([Box(center=[2.0, 0.0], size=[0.2, 2.0])])
    ring = SceneGraphSonarRing()
    np.testing.assert_array_equal(ring.measure(query, (-3.0, 0.0, 0.0)),
                                  np.full(8, 0.65))
    # Facing the wall 0.3 m beyond the body edge: the front pair reads the
    # perpendicular clearance along its beams' nearest rays.
    expected = SonarRing(obstacles=[Box(center=[2.0, 0.0],
                                        size=[0.2, 2.0])]).measure(
        (1.4, 0.0, 0.0))
    got = ring.measure(query, (1.4, 0.0, 0.0))
    np.testing.assert_allclose(got, expected, atol=1e-5)
    # s4's nearest ray leaves the edge at 10° and runs at -5° to the face.
    assert got[3] == pytest.approx(
        (1.9 - 1.4 - 0.2 * math.cos(math.radians(10.0)))
        / math.cos(math.radians(5.0)), abs=1e-5)
    # A ray origin inside a solid reads 0.
    assert ring.measure(query, (1.75, 0.0, 0.0))[3] == 0.0


@pytest.mark.parametrize("tolerance", [1e-3, 1e-5])
def test_tolerance_bounds_the_error_at_oblique_incidence(tolerance):
    """A cylinder met obliquely: the reading is short by at most
    tolerance / sin β (β the incidence from the surface)."""
    from drake_adaptive import Circle
    disk = Circle(center=[1.0, 0.25], radius=0.3)
    query = world_query([disk])
    ring = SceneGraphSonarRing(tolerance=tolerance,
                               sonar=SonarParams(beam_width_deg=0.0))
    analytic = SonarRing(obstacles=[disk],
                         sonar=SonarParams(beam_width_deg=0.0))
    errors = []
    for v in np.linspace(-0.3, 0.3, 61):
        pose = (0.2, v, 0.0)
        errors.append(analytic.measure(pose) - ring.measure(query, pose))
    errors = np.array(errors)
    assert errors.min() >= 0.0
    assert errors.max() <= 50 * tolerance
    assert errors.max() > 0.0 or tolerance < 1e-4


def test_grazing_ray_within_tolerance_echoes():
    """A ray running alongside a face closer than the tolerance echoes at
    once; one just outside it sees nothing."""
    sonar = SonarParams(beam_width_deg=0.0, angles_deg=[0.0] * 8)
    wall = Box(center=[1.0, 0.5], size=[2.0, 0.2])   # face at v = 0.4
    query = world_query([wall])
    ring = SceneGraphSonarRing(sonar=sonar, tolerance=1e-3)
    inside_tolerance = ring.measure(query, (0.0, 0.4 - 5e-4, 0.0))
    outside = ring.measure(query, (0.0, 0.4 - 2e-3, 0.0))
    assert inside_tolerance[0] == 0.0
    assert outside[0] == 0.65


def test_iteration_cap_reports_a_lower_bound():
    """With a cap of one step a ray that needs several reports the distance
    it reached, short of the true range."""
    from drake_adaptive import Circle
    disk = Circle(center=[0.8, 0.2], radius=0.25)
    query = world_query([disk])
    sonar = SonarParams(beam_width_deg=0.0)
    exact = SceneGraphSonarRing(sonar=sonar).measure(query, (0.0, 0.0, 0.0))
    capped = SceneGraphSonarRing(sonar=sonar, max_iterations=1).measure(
        query, (0.0, 0.0, 0.0))
    assert (capped <= exact + 1e-12).all()
    assert (capped < exact - 1e-4).any()


def test_senses_spheres_capsules_and_excludes_its_own_body():
    scene_graph = SceneGraph()
    source = scene_graph.RegisterSource("props")
    for k, (shape, xyz) in enumerate([(Sphere(0.2), [1.0, 0.0, 0.15]),
                                      (Capsule(0.1, 1.0), [0.0, 0.8, 0.15]),
                                      (BoxShape(0.2, 0.2, 0.2),
                                       [0.0, 0.0, 2.0])]):
        instance = GeometryInstance(RigidTransform(xyz), shape, f"g{k}")
        instance.set_proximity_properties(ProximityProperties())
        scene_graph.RegisterAnchoredGeometry(source, instance)
    body = RobotBodyGeometry(scene_graph, name="me")
    builder = DiagramBuilder()
    builder.AddSystem(scene_graph)
    builder.AddSystem(body)
    builder.Connect(body.get_geometry_pose_output_port(),
                    scene_graph.get_source_pose_port(body.source_id()))
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    body.get_pose_input_port().FixValue(body.GetMyContextFromRoot(context),
                                        [0.0, 0.0, 0.0])
    query = scene_graph.get_query_output_port().Eval(
        scene_graph.GetMyContextFromRoot(context))
    sonar = SonarParams(beam_width_deg=0.0)
    blind = SceneGraphSonarRing(sonar=sonar).measure(query, (0, 0, 0))
    assert (blind == 0.0).all()  # every ray starts on its own body
    ring = SceneGraphSonarRing(sonar=sonar,
                               excluded_geometries=body.body_geometry_ids())
    ranges = ring.measure(query, (0.0, 0.0, 0.0))
    # s1 looks left (+v) at the capsule's side (axis along z, radius 0.1,
    # 0.8 - 0.1 from P), the front pair ahead at the sphere.
    assert ranges[0] == pytest.approx(0.8 - 0.1 - 0.2, abs=1e-5)
    assert ranges[3] == pytest.approx(
        SonarRing(obstacles=[__import__("drake_adaptive").Circle(
            center=[1.0, 0.0], radius=0.2)], sonar=sonar).measure(
                (0, 0, 0))[3], abs=1e-4)
    assert ranges[7] == 0.65  # the box floats above the sonar plane


@pytest.mark.parametrize("ring, max_range", [("ring16", 0.65),
                                             ("laser270", 2.0)])
def test_any_ring_agrees_with_sonar_ring_on_the_same_world(ring, max_range):
    """16 and 720 beams: the ranges port is the ring's width and the
    readings are the analytic ring's, within the stated agreement, along a
    paper run (fig. 9, the cluttered maze)."""
    import dataclasses
    scenario = load_scenario(SCENARIOS / "fig9_cluttered_maze.yaml")
    sonar = dataclasses.replace(scenario.sonar.with_ring(ring),
                                max_range=max_range)
    query = world_query(scenario=scenario)
    analytic = SonarRing(obstacles=scenario.obstacles, sonar=sonar)
    traced = SceneGraphSonarRing(sonar=sonar)
    assert traced.get_ranges_output_port().size() == len(sonar.angles_deg)
    assert analytic.get_ranges_output_port().size() == len(sonar.angles_deg)
    poses = simulate(scenario).poses[::40]
    expected = np.array([analytic.measure(p) for p in poses])
    got = np.array([traced.measure(query, p) for p in poses])
    assert got.shape == (len(poses), len(sonar.angles_deg))
    assert (expected < max_range).mean() > 0.1
    # 720 rays meet surfaces at every incidence: the error is within
    # tolerance / sin β (the class's bound; 50 tolerances is β > 1.2°, as
    # test_tolerance_bounds_the_error_at_oblique_incidence allows), and
    # AGREEMENT for all but a few grazing rays (measured: 1 of 33,840
    # readings at 1.0003e-4 m).
    np.testing.assert_allclose(got, expected, rtol=0,
                               atol=50 * traced.tolerance)
    assert (np.abs(got - expected) <= AGREEMENT).mean() > 0.999
    assert (got <= expected + 1e-12).all()


def test_the_rays_left_untraced_are_those_the_trace_finds_clear():
    """The dense ring's cull (rays no geometry's plane lets near) reads
    exactly what tracing every ray reads."""
    import dataclasses
    scenario = load_scenario(SCENARIOS / "fig10_mixed_shapes.yaml")
    sonar = dataclasses.replace(scenario.sonar.with_ring("laser270"),
                                max_range=3.0)
    query = world_query(scenario=scenario)
    culled = SceneGraphSonarRing(sonar=sonar)
    every = SceneGraphSonarRing(sonar=sonar)
    every._may_echo = lambda around, *_: np.ones(len(every._rays), bool)
    skipped = 0
    for pose in simulate(scenario).poses[::60]:
        u, v, theta = pose
        around = culled._near(query, np.array([u, v, culled._height]),
                              culled._reach)
        if around:
            skipped += (~culled._may_echo(around, u, v, math.cos(theta),
                                          math.sin(theta))).sum()
        np.testing.assert_array_equal(culled.measure(query, pose),
                                      every.measure(query, pose))
    assert skipped > 100  # the cull did skip rays
