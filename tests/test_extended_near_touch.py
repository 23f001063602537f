"""Where ``extended``'s rules let the kinematic robot's body within 0.1 m:
started at the multibody robot's poses a few
seconds before its three near-touches on the paper runs, each at 0.12 m
or more from every obstacle
(docs/multibody.md, "The three near-touches left are the planner's
rules").

Kept as strict expected failures. The multibody robot keeps 0.1 m on
the paper runs by its path error (``robot.path_error``: its stopping rule
sweeps a wider disc, docs/multibody.md); the kinematic robot, whose path
error is 0, comes within 0.1 m from these starts, whatever model of its
latency or braking the planner has (the kinematic plant drives exactly
what the planner models). A rule of the planner's own that keeps these
clear would make the kinematic robot keep 0.1 m too: the day one does,
pytest reports the pass (strict) and the mark comes off."""

import pytest

import drake_adaptive as da
from drake_adaptive.geometry.obstacles import ObstacleField

CLEARANCE = 0.1
"""The least clearance (m) the multibody runs are asked to keep."""

NEAR_TOUCHES = (
    # (world, the multibody robot's pose, its time on that run, seconds
    # to run from it: past the kinematic robot's least clearance).
    ("fig8_u_shapes", [2.952, 2.976, 1.815], "S1 at 8.2 s", 4.0),
    ("fig7_four_squares", [2.846, 1.579, 2.021], "S2 at 18.8 s", 3.0),
    ("fig8_u_shapes", [1.535, 3.792, -5.651], "S2 at 23.4 s", 4.0),
)


def _scenario(world, start):
    scenario = next(s for s in da.paper_scenarios() if s.name == world)
    scenario.planner_kind = "extended"
    scenario.starts = [start]
    return scenario


@pytest.mark.parametrize("world, start, when, t_max", NEAR_TOUCHES)
def test_each_start_keeps_more_than_the_clearance_asked(world, start, when,
                                                        t_max):
    """Not xfail: a start already within 0.1 m would make the test below
    one that cannot pass."""
    scenario = _scenario(world, start)
    start_clearance = ObstacleField(scenario.obstacles).signed_distance(
        start[:2]) - scenario.robot.body_radius
    assert start_clearance >= CLEARANCE + 0.02, (world, when, start_clearance)


@pytest.mark.xfail(strict=True, reason=(
    "eq. (9) turns round a wall's tip or past a box at the clearance the "
    "stopping rule's margin (d_s_min) and the tracking corridor (the "
    "body's half-width) allow: 0.058-0.089 m from these starts; the "
    "rules tried are in docs/multibody.md"))
@pytest.mark.parametrize("world, start, when, t_max", NEAR_TOUCHES,
                         ids=[f"{w}-{when.split()[0]}"
                              for w, _, when, _ in NEAR_TOUCHES])
def test_the_kinematic_robot_keeps_a_tenth_of_a_metre(world, start, when,
                                                      t_max):
    result = da.simulate(_scenario(world, start), 0, t_max=t_max)
    assert result.outcome != "collision", result.reason
    assert result.min_clearance >= CLEARANCE, (
        f"{world} from the multibody pose of {when}: least clearance "
        f"{result.min_clearance:.3f} m")
