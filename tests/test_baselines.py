"""Each baseline's deciding rule on a world built for it: Bug2's leave
(on the m-line, nearer the goal than the hit point), TangentBug's choice
of the endpoint that minimises the heuristic and its leave (d_reach below
d_followed), and VFH's valley selection. ``tests/test_planners.py`` holds
the contract every planner shares; these say that each does what its
paper says, so that breaking a rule fails a test."""

import math

import numpy as np
import pytest

import drake_adaptive as da
from drake_adaptive.mode import Mode
from drake_adaptive.planners import make_planner
from drake_adaptive.planners.bug2 import M_LINE_TOLERANCE, TOUR_BEGUN
from drake_adaptive.planners.tangent_bug import free_way
from drake_adaptive.planners.vfh import CAP, CELL, GRID, VFHMemory
from drake_adaptive.systems.beams import echo_points


def _run(kind, goal, boxes, start=(0.0, 0.0, 0.0)):
    scenario = da.Scenario(
        name=f"{kind}_world", goal=list(goal), starts=[list(start)],
        obstacles=[da.Box(center=list(c), size=list(s)) for c, s in boxes],
        t_max=600.0, planner_kind=kind)
    return scenario, da.simulate(scenario)


def _follow_episodes(modes):
    """(first, last) ticks of every run of boundary following, the ticks
    whose update decided a mode other than motion tracking (and the goal
    reached): ``modes[k+1]`` is what the update at tick k decided, from
    ``poses[k]``, ``ranges[k]`` (see ``test_paper_suite``); and the first
    tick of a run still open at the end (None if none)."""
    following = ~np.isin(modes[1:], [Mode.MOTION_TRACKING,
                                     Mode.GOAL_REACHED])
    episodes, first = [], None
    for k, f in enumerate(following):
        if f and first is None:
            first = k
        elif not f and first is not None:
            episodes.append((first, k - 1))
            first = None
    return episodes, first


def _d_ro(pose, goal):
    return math.hypot(pose[0] - goal[0], pose[1] - goal[1])


# --- Bug2 ---------------------------------------------------------------------

# A wall across the m-line with a hook on its top: following the wall with
# it on the right, the robot runs back under the hook along the m-line,
# farther from the goal than its hit point, then over the top and down the
# far side, where it meets the m-line again nearer the goal.
HOOK_GOAL = (5.0, 0.0)
HOOK = [((2.5, 0.0), (0.2, 2.4)), ((1.85, 1.3), (1.3, 0.2)),
        ((1.3, 0.9), (0.2, 1.0))]


def test_bug2_leaves_only_on_the_m_line_nearer_than_its_hit_point():
    scenario, result = _run("bug2", HOOK_GOAL, HOOK)
    assert result.outcome == "reached", result.reason
    episodes, open_ = _follow_episodes(result.modes)
    assert open_ is None and len(episodes) == 1
    first, last = episodes[0]
    poses = result.poses
    hit = poses[first]
    d_hit = _d_ro(hit, HOOK_GOAL)
    # The world does what it is built for: after the tour has begun the
    # robot is on the m-line (v = 0) farther from the goal than the hit.
    back = [k for k in range(first, last + 1)
            if abs(poses[k][1]) <= M_LINE_TOLERANCE
            and math.dist(poses[k][:2], hit[:2]) > TOUR_BEGUN
            and _d_ro(poses[k], HOOK_GOAL) > d_hit]
    assert back, "the follower never crossed the m-line behind the hit"
    # Bug2 left there not, but where the m-line is nearer the goal.
    leave = poses[last + 1]
    assert abs(leave[1]) <= M_LINE_TOLERANCE + scenario.planner.d_n
    assert _d_ro(leave, HOOK_GOAL) < (
        d_hit - scenario.planner.leave_margin)
    assert leave[0] > 2.6  # beyond the wall, on the goal's side


# --- TangentBug ---------------------------------------------------------------

@pytest.mark.parametrize("side", [1.0, -1.0])
def test_tangent_bug_goes_round_by_the_endpoint_nearer_the_goal(side):
    """A wall across the way, the goal beyond it to one side: the endpoint
    on the goal's side of the wall has the smaller d(x, O) + d(O, goal),
    so the robot passes the wall on that side (mirrored: the other)."""
    goal = (4.0, side * 0.6)
    _, result = _run("tangent-bug", goal, [((2.0, -side * 0.4),
                                              (0.2, 1.6))])
    assert result.outcome == "reached", result.reason
    at_wall = result.poses[np.argmin(np.abs(result.poses[:, 0] - 2.0))]
    assert side * at_wall[1] > 0.4 + 0.2  # past the wall's end, body clear


def test_tangent_bug_leaves_when_d_reach_is_below_d_followed():
    """Behind the hook's wall: the robot follows the boundary until the
    point T it sees free towards the goal is nearer the goal than every
    boundary point seen while following (d_reach < d_followed), and not
    before; it starts following with d_followed = d_ro (the paper's)."""
    scenario, result = _run("tangent-bug", HOOK_GOAL, HOOK)
    assert result.outcome == "reached", result.reason
    sonar, margin = scenario.sonar, scenario.planner.leave_margin
    episodes, open_ = _follow_episodes(result.modes)
    assert open_ is None and episodes
    long_follow = False
    for first, last in episodes:
        d_followed = _d_ro(result.poses[first], HOOK_GOAL)
        for k in range(first, last + 2):
            pose, ranges = result.poses[k], result.ranges[k]
            seen = [math.dist(p, HOOK_GOAL) for p, r in zip(
                echo_points(pose, ranges, sonar), ranges)
                if r < sonar.max_range]
            d_followed = min([d_followed] + seen)
            free, d_reach = free_way(pose, ranges, HOOK_GOAL, sonar)
            leaves = free and d_reach < d_followed - margin
            if k <= last:
                # Still following: the leave condition did not hold, or
                # an obstacle was within d_s ahead (the hit rule).
                assert not leaves or min(ranges[2:6]) < (
                    scenario.planner.d_s) or min(
                    ranges[1], ranges[6]) < 0.5 * scenario.planner.d_s, k
            else:
                assert leaves, (k, d_reach, d_followed)
        long_follow |= last - first > 100
    assert long_follow  # the wall was followed, not just touched


# --- VFH ----------------------------------------------------------------------

def _arc_memory(planner, openings, radius=0.8):
    """A certainty grid holding a ring of obstacle cells ``radius`` (m)
    round the origin, open on the bearings (deg) of ``openings``."""
    grid = np.zeros((GRID, GRID), dtype=np.uint8)
    memory = VFHMemory(origin=(-GRID * CELL / 2, -GRID * CELL / 2),
                       grid=grid)
    for deg in np.arange(-180.0, 180.0, 0.5):
        if any(lo <= deg <= hi for lo, hi in openings):
            continue
        i, j = planner._cell(memory, radius * math.cos(math.radians(deg)),
                             radius * math.sin(math.radians(deg)))
        grid[i, j] = CAP
    return memory


def _heading(planner, memory, goal_deg):
    heading = planner._steer(memory, (0.0, 0.0, 0.0), math.radians(goal_deg))
    return math.degrees(math.atan2(math.sin(heading), math.cos(heading)))


@pytest.mark.parametrize("goal_deg, middle", [(60.0, 90.0), (-60.0, -90.0),
                                              (20.0, 90.0)])
def test_vfh_steers_into_the_middle_of_the_narrow_valley_nearest_the_goal(
        goal_deg, middle):
    """Two openings of 120° centred at ±90°; the enlargement by the body
    and d_s/2 leaves each a valley of at most S_MAX sectors: a narrow one,
    entered at its middle. The goal's sector is blocked; the valley
    nearest it is chosen."""
    planner = make_planner("vfh")
    memory = _arc_memory(planner, [(30.0, 150.0), (-150.0, -30.0)])
    assert abs(_heading(planner, memory, goal_deg) - middle) <= 5.0


def test_vfh_enters_a_wide_valley_from_the_border_nearest_the_goal():
    """One opening of 140° (bearings 0..140): a valley wider than S_MAX.
    With the goal outside it the robot enters S_MAX/2 sectors inside the
    border nearest the goal; with the goal inside, far enough from both
    borders, it heads for the goal."""
    planner = make_planner("vfh")
    memory = _arc_memory(planner, [(0.0, 140.0)])
    from_low = _heading(planner, memory, -10.0)
    from_high = _heading(planner, memory, 170.0)
    assert 0.0 < from_low < 70.0 < from_high < 140.0
    assert from_high - from_low >= 10.0
    assert _heading(planner, memory, 70.0) == pytest.approx(70.0)


def test_vfh_passes_an_obstacle_on_the_side_of_the_nearer_valley():
    """A wall across the way that reaches farther below the line to the
    goal than above it: the free valley above is nearer the goal's
    direction, and the robot goes round the wall's upper end."""
    _, result = _run("vfh", (4.0, 0.0), [((1.5, -0.5), (0.2, 1.6))])
    assert result.outcome == "reached", result.reason
    at_wall = result.poses[np.argmin(np.abs(result.poses[:, 0] - 1.5))]
    assert at_wall[1] > 0.3 + 0.2
