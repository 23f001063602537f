"""A known hole in ``extended``'s rules: an obstacle's corner in the ring's
blind wedge beside the rim (docs/multibody.md, "Why the physics comes
closer").

Kept as a strict expected failure: the day a rule keeps this body clear,
the test passes, pytest reports it (strict), and the mark comes off."""

import pytest

import drake_adaptive as da

PHYSICS_POSE = [2.712, 1.485, 2.192]
"""The multibody robot's pose on fig. 7 S2 at t = 7.0 s (``extended``),
entering the 0.6 m gap between the squares at (1.8, 2.1) and (3.0, 2.2)."""


@pytest.mark.xfail(strict=True, reason=(
    "the corner of the square at (3.0, 2.2) comes to the rim between the "
    "-50 and -90 degree sonars, where no cone sees it and the echo map "
    "keeps it 4.5 cm off; no rule tried keeps the body clear there "
    "without costing BARN worlds (docs/multibody.md)"))
def test_the_kinematic_robot_keeps_clear_of_a_corner_in_the_blind_wedge():
    scenario = next(s for s in da.paper_scenarios()
                    if s.name == "fig7_four_squares")
    scenario.planner_kind = "extended"
    scenario.starts = [PHYSICS_POSE]
    result = da.simulate(scenario, 0, t_max=5.0)
    assert result.outcome != "collision", result.reason
    assert result.min_clearance > 0.0
