"""The benchmark's pieces that can be checked without timing them."""

import math

import numpy as np

import drake_adaptive as da

from conftest import SCENARIOS
from drake_adaptive.benchmarks.timing import (
    LARGE_CASES, BenchRow, drake_floor, floor_diagram, large_world)
from drake_adaptive.geometry.obstacles import ObstacleField
from drake_adaptive.loop.rows import RunRow
from drake_adaptive.worlds.validation import validate_scenario


def test_floor_loop_has_the_loops_shape():
    diagram = floor_diagram(0.1)
    names = {s.get_name() for s in diagram.GetSystems()}
    assert {"plant", "sonar", "planner", "controller", "goal"} <= names
    # The same wiring as the project's loop: no algebraic loop, and the
    # wheel speeds reach the plant through the controller.
    plant = diagram.GetSubsystemByName("plant")
    assert not plant.HasAnyDirectFeedthrough()
    per_tick = drake_floor(sim_time=1.0, repeats=1)
    assert math.isfinite(per_tick) and per_tick > 0.0


def test_large_worlds_are_what_they_say():
    for name, (count, kind, side, t_max) in LARGE_CASES.items():
        if count > 1000:
            continue  # the same code; the small ones suffice here
        scenario = large_world(count, kind, side, t_max)
        assert len(scenario.obstacles) == count
        field = ObstacleField(scenario.obstacles)
        u0, v0, u1, v1 = field.bounds()
        assert -1.0 < u0 and u1 < side + 1.0 and -1.0 < v0 and v1 < side + 1
        points = np.array([scenario.starts[0][:2], scenario.goal])
        assert (field.signed_distances(points) > 0.5).all()
        validate_scenario(scenario)


def test_bench_names_starts_as_the_figures_do(capsys):
    # `bench` prints S1, S2, ... as the table and the figures; start_index
    # stays 0-based in the JSON.
    from drake_adaptive.cli import main
    path = str(SCENARIOS / "fig8_u_shapes.yaml")
    assert main(["bench", path, "--repeats", "1"]) == 0
    lines = [line for line in capsys.readouterr().out.splitlines()
             if line.startswith("fig8_u_shapes")]
    assert [line.split()[1] for line in lines] == ["S1", "S2"]
    row = BenchRow(run=RunRow(scenario="x", start_index=1, outcome="reached",
                              ticks=10, sim_time=1.0), wall_times=[0.01])
    assert row.as_dict()["start_index"] == 1 and " S2 " in row.line()


def test_barn_cost_times_every_planner_on_every_world():
    import os
    from drake_adaptive.benchmarks.barn_cost import barn_cost
    folder = os.path.join(os.path.dirname(__file__), "data", "barn")
    cost = barn_cost(folder, [2], planners=("paper", "extended"), repeats=1)
    assert set(cost["planners"]) == {"paper", "extended"}
    for row in cost["planners"].values():
        assert row["runs"] == 1 and sum(row["outcomes"].values()) == 1
        assert "error" not in row["outcomes"], row
        assert row["median_wall_s"] > 0.0 and row["median_cpu_s"] > 0.0
    # Each ratio is a median over the last planner's.
    ratio = cost["ratios"]["paper"]
    assert set(cost["ratios"]) == {"paper"}
    assert ratio["wall"] == cost["planners"]["paper"]["median_wall_s"] / \
        cost["planners"]["extended"]["median_wall_s"]


def test_ring_cost_times_every_named_ring():
    from drake_adaptive.benchmarks.ring_cost import ring_cost, ring_cost_line
    scenario = da.Scenario(
        name="wall", goal=[3.0, 0.0], starts=[[0.0, 0.05, 0.0]],
        obstacles=[da.Box(center=[1.5, 0.0], size=[0.3, 1.0])], t_max=60.0)
    rows = ring_cost(scenario, ["paper8", "laser270"], traced_every=25)
    assert [r["ring"] for r in rows] == ["paper8", "laser270"]
    assert [r["beams"] for r in rows] == [8, 720]
    assert [r["rays"] for r in rows] == [24, 720]
    assert rows[1]["max_range"] == 4.0
    for row in rows:
        assert row["outcome"] == "reached"
        assert row["ticks"] > 10
        assert row["agreement_m"] < 1e-3
        assert min(row[k] for k in ("sonar_us", "scenegraph_us",
                                    "planner_us", "loop_us")) > 0.0
        assert row["ring"] in ring_cost_line(row)


def test_the_plant_alone_is_the_loops_plant_under_a_constant_command():
    """The cost's reference: the same world and robot, no loop systems,
    the wheels driven at a constant 0.04 m/s along the freest heading: the
    robot goes straight at about that speed and touches nothing."""
    from pydrake.systems.analysis import Simulator
    from drake_adaptive.benchmarks.timing import (
        multibody_cost, plant_alone_diagram)
    from drake_adaptive.loop.diagram import build_diagram
    from drake_adaptive.worlds.scenario import load_scenario
    scenario = load_scenario(SCENARIOS / "fig7_four_squares.yaml")
    diagram = plant_alone_diagram(scenario, 1)
    loop = build_diagram(scenario, 1, robot="multibody")
    names = {s.get_name() for s in diagram.GetSystems()}
    assert names == {"plant", "scene_graph", "wheel_command"}
    plant = diagram.GetSubsystemByName("plant")
    assert plant.num_positions() == loop.GetSubsystemByName(
        "plant").num_positions()
    simulator = Simulator(diagram)
    context = plant.GetMyContextFromRoot(simulator.get_context())
    field = ObstacleField(scenario.obstacles)
    start = np.array(scenario.starts[1][:2])
    for t in (5.0, 10.0, 20.0):
        simulator.AdvanceTo(t)
        xy = plant.EvalBodyPoseInWorld(
            context, plant.GetBodyByName("chassis")).translation()[:2]
        assert field.signed_distances(np.array([xy]))[0] > 0.25
    assert 0.7 < np.hypot(*(xy - start)) < 0.85  # 0.8 m at 0.04 m/s
    cost = multibody_cost(scenario, 1, sim_time=0.5, repeats=1)
    assert cost["ratio"] > 0.0 and len(cost["walls"]["loop"]) == 1
