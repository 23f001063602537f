"""Where ``extended``'s rules let the body within 0.1 m, whichever robot
drives: the kinematic robot started at the multibody robot's poses a few
seconds before its three near-touches on the paper runs
(docs/multibody.md, "The three near-touches left are the planner's
rules").

Kept as strict expected failures: they are what a rule for "every run's
clearance ≥ 0.1 m" on the multibody robot must pass first (the kinematic
plant is the planner's model of the robot, so no better model of the
robot keeps these clear). The day a rule does, pytest reports the pass
(strict) and the mark comes off."""

import pytest

import drake_adaptive as da

CLEARANCE = 0.1
"""The least clearance (m) the multibody runs are asked to keep."""

NEAR_TOUCHES = (
    # (world, the multibody robot's pose, its time on that run, seconds
    # to run from it: past the kinematic robot's least clearance).
    ("fig8_u_shapes", [2.935, 3.001, 2.595], "S1 at 9.0 s", 4.0),
    ("fig7_four_squares", [2.804, 1.609, 1.604], "S2 at 21.0 s", 9.0),
    ("fig8_u_shapes", [1.535, 3.792, -5.651], "S2 at 23.4 s", 4.0),
)


@pytest.mark.xfail(strict=True, reason=(
    "eq. (9) turns round a wall's tip or past a box at the clearance the "
    "stopping rule's margin (d_s_min) and the tracking corridor (the "
    "body's half-width) allow: 0.058-0.080 m from these starts; the "
    "rules tried are in docs/multibody.md"))
@pytest.mark.parametrize("world, start, when, t_max", NEAR_TOUCHES,
                         ids=[f"{w}-{when.split()[0]}"
                              for w, _, when, _ in NEAR_TOUCHES])
def test_the_kinematic_robot_keeps_a_tenth_of_a_metre(world, start, when,
                                                      t_max):
    scenario = next(s for s in da.paper_scenarios() if s.name == world)
    scenario.planner_kind = "extended"
    scenario.starts = [start]
    result = da.simulate(scenario, 0, t_max=t_max)
    assert result.outcome != "collision", result.reason
    assert result.min_clearance >= CLEARANCE, (
        f"{world} from the multibody pose of {when}: least clearance "
        f"{result.min_clearance:.3f} m")
