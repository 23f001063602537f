"""Seeded random worlds, and the safety property on a few hundred of them:
no collision, and every run ends with an outcome of its own."""

import math
import os

import pytest

from drake_adaptive.cli import main
from drake_adaptive.geometry.obstacles import Box, Circle, ObstacleField, Polygon
from drake_adaptive.engine.batch import ERROR, run_worlds
from drake_adaptive.worlds.scenario import load_scenario
from drake_adaptive.params import PlannerParams
from drake_adaptive.worlds.validation import check_scenario, polygon_problem
from drake_adaptive.worlds.random_worlds import WorldOptions, random_world, write_scenario

SMALL = WorldOptions(size=4.0, max_obstacles=5, min_separation=1.2,
                     t_max=250.0)
"""Small worlds with a short t_max, so that CI runs a few hundred."""


def test_same_seed_same_world_and_seeds_differ():
    assert random_world(3) == random_world(3)
    assert random_world(3).obstacles != random_world(4).obstacles


def test_worlds_are_valid_and_start_and_goal_are_free():
    options = WorldOptions()
    kinds = set()
    for seed in range(60):
        scenario = random_world(seed, options)
        assert check_scenario(scenario) == []
        field = ObstacleField(scenario.obstacles)
        start, goal = scenario.starts[0][:2], scenario.goal
        clear = scenario.robot.body_radius + options.free_margin
        assert field.signed_distance(start) >= clear
        assert field.signed_distance(goal) >= clear
        assert math.dist(start, goal) >= options.min_separation
        assert (options.min_obstacles <= len(scenario.obstacles)
                <= options.max_obstacles)
        for obstacle in scenario.obstacles:
            if isinstance(obstacle, Polygon):
                assert polygon_problem(obstacle.vertices) is None
            kinds.add("wall" if isinstance(obstacle, Box) and min(
                obstacle.size) <= 0.2 and max(obstacle.size) >= 1.0 else
                type(obstacle).__name__)
    assert kinds >= {"Box", "Circle", "Polygon", "wall"}


def test_a_world_written_out_loads_back_the_same(tmp_path):
    scenario = random_world(12)
    path = write_scenario(scenario, tmp_path / "w.yaml")
    loaded = load_scenario(path)
    assert loaded == scenario


@pytest.mark.parametrize("with_noise, seeds", [
    (False, range(10_000, 10_200)), (True, range(20_000, 20_060))])
def test_no_collision_in_a_few_hundred_worlds(with_noise, seeds):
    report = run_worlds(list(seeds), options=SMALL, with_noise=with_noise,
                        workers=min(2, os.cpu_count() or 1))
    assert len(report.rows) == len(seeds)
    assert [r.world for r in report.rows] == [f"random_{s}" for s in seeds]
    bad = [(r.world, r.outcome, r.reason) for r in report.rows
           if r.outcome in ("collision", ERROR, "fault")]
    assert bad == []
    assert all(r.min_clearance > 0.0 for r in report.rows)
    # Success is counted on the truth: no run is called reached whose true
    # end lies farther than the tolerance, and every missed one does.
    tolerance = PlannerParams().goal_tolerance
    for r in report.rows:
        if r.outcome == "reached":
            assert r.goal_miss <= tolerance + 1e-9, r
        if r.outcome == "missed":
            assert r.goal_miss > tolerance, r
    # Only a timeout runs to t_max.
    for r in report.rows:
        assert (r.outcome == "timeout") == (
            r.sim_time >= SMALL.t_max - 0.1 - 1e-6), r
    # The worlds are not trivial: most end at the object (on the truth
    # within the tolerance, or believed), but not all.
    counts = report.outcome_counts()
    assert counts["reached"] + counts["missed"] >= 0.6 * len(seeds)
    if not with_noise:
        # Without noise the belief is the truth: nothing is missed.
        assert counts["missed"] == 0


def test_random_command_reports_counts_and_saves_failures(tmp_path, capsys):
    seeds = [12, 13, 14]
    expected = run_worlds(seeds, workers=1)
    folder = tmp_path / "failures"
    status = main(["random", "-n", "3", "--seed", "12", "--workers", "1",
                   "--save-failures", str(folder), "--quiet"])
    out = capsys.readouterr().out
    # Exit status as simulate's: 0 only when every run reached.
    assert status == (0 if not expected.failures else 1)
    assert "3 random worlds, seeds 12..14" in out
    counts = expected.outcome_counts()
    assert "  ".join(f"{k} {v}" for k, v in counts.items()) in out
    failures = expected.failures
    assert failures, "choose seeds with a failure, to test --save-failures"
    lines = out.splitlines()
    assert max(map(len, lines)) <= 100  # details go to the saved files
    for run in failures:
        seed = run.world.split("_")[1]
        head = f"seed {seed}: {run.outcome}: "
        line, = [x.strip() for x in lines if x.strip().startswith(head)]
        # The run's own reason, cut to the width with an ellipsis.
        shown = line[len(head):]
        assert shown == run.reason or (shown.endswith("…") and
                                       run.reason.startswith(shown[:-1]))
    assert sorted(os.listdir(folder)) == sorted(
        f"{run.world}.yaml" for run in failures)
    for run in failures:
        replay = load_scenario(folder / f"{run.world}.yaml")
        assert replay == random_world(int(run.world.split("_")[1]))
