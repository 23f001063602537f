"""Sensor and odometry noise: off by default, seeded, and seen only by the
planner and controller (collisions are judged on the true pose)."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_adaptive.loop.diagram import build_diagram
from drake_adaptive.systems.noise import (
    NoiseParams, NoisyRanges, OdometryDrift, compose, relative_step)
from drake_adaptive.worlds.scenario import load_scenario
from drake_adaptive.mode import Mode
from drake_adaptive.loop.simulate import simulate

D_E = 0.65


def _names(diagram):
    """The names of the systems of ``diagram`` and of its sub-Diagrams
    (the robot's systems are inside its box)."""
    from pydrake.systems.framework import Diagram
    names = set()
    for system in diagram.GetSystems():
        names.add(system.get_name())
        if isinstance(system, Diagram):
            names |= _names(system)
    return names


def test_default_diagram_has_no_noise(paper_scenario_path):
    scenario = load_scenario(paper_scenario_path("fig8_u_shapes"))
    assert not scenario.noise.enabled
    names = _names(build_diagram(scenario))
    assert {"plant", "sonar", "planner", "controller", "goal"} <= names
    assert not names & {"odometry", "range_noise"}


def test_noise_systems_only_when_enabled(paper_scenario_path):
    scenario = load_scenario(paper_scenario_path("fig8_u_shapes"))
    scenario.noise = NoiseParams(range_sigma=0.01)
    names = _names(build_diagram(scenario))
    assert "range_noise" in names and "odometry" not in names
    scenario.noise = NoiseParams(drift_heading=0.01)
    names = _names(build_diagram(scenario))
    assert "odometry" in names and "range_noise" not in names


def _sample_ranges(noise, true_ranges, ticks=400, period=0.1):
    """The NoisyRanges output at each of ``ticks`` periods."""
    builder = DiagramBuilder()
    source = builder.AddSystem(ConstantVectorSource(true_ranges))
    noisy = builder.AddSystem(NoisyRanges(noise=noise, max_range=D_E,
                                          count=len(true_ranges),
                                          period=period))
    builder.Connect(source.get_output_port(), noisy.get_input_port())
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    own = noisy.GetMyContextFromRoot(context)
    samples = []
    for k in range(ticks):
        context.SetTime(k * period)
        samples.append(noisy.get_output_port().Eval(own).copy())
    return np.array(samples)


TRUE = [0.3, 0.65, 0.0, 0.64, 0.5, 0.65, 0.2, 0.1]


def test_range_noise_statistics():
    sigma = 0.02
    samples = _sample_ranges(NoiseParams(range_sigma=sigma, seed=4), TRUE)
    assert ((samples >= 0.0) & (samples <= D_E)).all()
    # No echo stays no echo: noise does not invent obstacles.
    assert (samples[:, [1, 5]] == D_E).all()
    # Unclipped echoes: mean and spread as asked (400 samples: 5 sigma).
    for i in (0, 4, 6):
        assert abs(samples[:, i].mean() - TRUE[i]) < 5 * sigma / 20
        assert samples[:, i].std() == pytest.approx(sigma, rel=0.2)


def test_missed_echoes():
    samples = _sample_ranges(NoiseParams(miss_probability=0.25, seed=1),
                             TRUE, ticks=800)
    missed = samples[:, [0, 2, 4, 6, 7]] == D_E
    assert missed.mean() == pytest.approx(0.25, abs=0.04)
    kept = samples[:, [0, 2, 4, 6, 7]][~missed]
    assert set(np.round(kept, 12)) <= set(TRUE)  # No gaussian asked for.
    assert (_sample_ranges(NoiseParams(miss_probability=1.0), TRUE)
            == D_E).all()


def test_range_noise_is_seeded():
    a = _sample_ranges(NoiseParams(range_sigma=0.02, seed=7), TRUE, 20)
    b = _sample_ranges(NoiseParams(range_sigma=0.02, seed=7), TRUE, 20)
    c = _sample_ranges(NoiseParams(range_sigma=0.02, seed=8), TRUE, 20)
    assert (a == b).all() and not (a == c).all()
    # Constant within a period, new in the next.
    assert not (a[0] == a[1]).all()


def test_compose_and_relative_step_are_inverse():
    start, end = (1.0, -2.0, 0.7), (1.3, -1.6, 1.9)
    assert np.allclose(compose(start, relative_step(start, end)), end)


def _drive(noise, ticks=300):
    """An odometry fed a robot driving a circle; (true, estimate) poses."""
    builder = DiagramBuilder()
    odometry = builder.AddSystem(OdometryDrift(noise=noise))
    builder.ExportInput(odometry.get_input_port(), "pose")
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    own = odometry.GetMyContextFromRoot(context)
    port = diagram.GetInputPort("pose")
    true, estimate = [], []
    for k in range(ticks):
        t = 0.1 * k
        pose = [math.cos(0.1 * t), math.sin(0.1 * t), 0.1 * t + math.pi / 2]
        port.FixValue(context, pose)
        if k == 0:
            simulator.Initialize()
        else:
            simulator.AdvanceTo(t)
        true.append(pose)
        estimate.append(odometry.get_output_port().Eval(own).copy())
    return np.array(true), np.array(estimate)


def test_odometry_without_noise_is_the_true_pose():
    true, estimate = _drive(NoiseParams())
    assert np.allclose(true, estimate, atol=1e-12)


def test_odometry_drift_grows_and_is_seeded():
    noise = NoiseParams(drift_distance=0.05, drift_heading=0.05, seed=3)
    true, estimate = _drive(noise)
    error = np.hypot(*(true[:, :2] - estimate[:, :2]).T)
    assert error[1] < 1e-3 < error[-1]
    again = _drive(noise)[1]
    assert (again == estimate).all()
    assert not (_drive(NoiseParams(drift_distance=0.05, drift_heading=0.05,
                                   seed=4))[1] == estimate).all()


def test_noisy_run_is_judged_on_the_true_pose(paper_scenario_path):
    scenario = load_scenario(paper_scenario_path("fig8_u_shapes"))
    scenario.noise = NoiseParams(range_sigma=0.01, miss_probability=0.05,
                                 drift_distance=0.02, drift_heading=0.03,
                                 seed=11)
    result = simulate(scenario, 0)
    # The planner stopped on its drifted belief (within the tolerance);
    # the true pose is farther: the judge calls it missed, not reached.
    assert result.outcome == "missed"
    assert result.modes[-1] == Mode.GOAL_REACHED
    # The logs hold the true pose: the robot's true end pose is where the
    # reason says, and the true distance to the object is reported.
    u, v = result.end_pose[:2]
    assert f"({u:.3f}, {v:.3f})" in result.reason
    miss = math.hypot(u - 3.0, v - 5.5)
    assert result.goal_miss == pytest.approx(miss, abs=1e-12)
    assert f"the true robot is {miss:.3f} m from it" in result.reason
    assert miss > scenario.planner.goal_tolerance
    # Noise changed the run (same world without noise differs).
    clean = simulate(load_scenario(paper_scenario_path("fig8_u_shapes")), 0)
    assert clean.ticks != result.ticks or clean.end_pose != result.end_pose


def test_range_noise_is_as_wide_as_the_ring():
    """The loop sizes the noise system by the ring: a 16-sonar robot's
    planner sees 16 noisy readings."""
    import drake_adaptive as da
    from drake_adaptive.params import SonarParams
    from drake_adaptive.systems.noise import NoiseParams, NoisyRanges
    scenario = da.Scenario(
        name="ring16_noise", goal=[3.0, 0.0], starts=[[0.0, 0.0, 0.0]],
        obstacles=[da.Circle(center=[1.5, 0.6], radius=0.3)], t_max=100.0,
        planner_kind="extended", sonar=SonarParams().with_ring("ring16"),
        noise=NoiseParams(range_sigma=0.01, seed=3))
    diagram = da.build_diagram(scenario)
    noisy = da.loop.diagram.robot_system(diagram, "range_noise")
    assert isinstance(noisy, NoisyRanges)
    assert noisy.get_input_port().size() == 16
    assert noisy.get_output_port().size() == 16
    result = da.simulate(scenario)
    assert result.outcome == "reached", result.reason
    assert result.ranges.shape[1] == 16
