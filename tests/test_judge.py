"""The judge on real logs, fed in batch-sized slices as the Simulator's
monitor feeds it: every deciding tick is pinned, and must not move with
the batch boundaries (batches of 1, 2, 3, 7, 50 samples near the deciding
sample, and batches ending just before, at and after it).

The logs in tests/data/judge/ are recorded by tests/data/judge/record.py
(a paper run, a noisy random world, a post in the sonars' blind gap, a
closed ring of walls, a random world without progress), so these ticks do not move when the planner does.
"""

import math
import pathlib
import sys

import numpy as np
import pytest

from drake_adaptive import Circle, Mode
from drake_adaptive.loop.judge import StuckRule
from drake_adaptive.geometry.obstacles import ObstacleField

from judge_feed import Feed, batch_schedules, judge_in_batches

DATA = pathlib.Path(__file__).parent / "data" / "judge"
sys.path.insert(0, str(DATA))
from record import worlds  # noqa: E402

WORLDS = worlds()


def _log(name):
    data = np.load(DATA / f"{name}.npz")
    return {key: data[key] for key in data.files}


def _decide(name, schedule, *, radius=None, goal_tolerance=None,
            obstacles=None, stuck=None):
    log = _log(name)
    feed = Feed(log["times"], log["poses"], log["modes"], log["goal"],
                radius=float(log["radius"] if radius is None else radius),
                goal_tolerance=float(log["goal_tolerance"]
                                     if goal_tolerance is None
                                     else goal_tolerance))
    scenario = WORLDS[name][0]
    judge = judge_in_batches(
        feed, schedule, stuck=stuck,
        obstacles=scenario.obstacles if obstacles is None else obstacles)
    return judge.verdicts[0], log


def _tick(verdict, log):
    assert verdict.end_time is not None, verdict
    return int(np.flatnonzero(np.isclose(log["times"], verdict.end_time))[0])


def _every_schedule(name, decisive, **options):
    """The verdict under every batch schedule; asserts they all agree on
    the tick ``decisive``."""
    total = len(_log(name)["times"])
    verdicts = []
    for schedule in batch_schedules(total, decisive):
        verdict, log = _decide(name, schedule, **options)
        assert _tick(verdict, log) == decisive, (schedule[:3], verdict)
        verdicts.append(verdict)
    assert len({(v.outcome, v.reason) for v in verdicts}) == 1
    return verdicts[0]


def test_collision_is_decided_at_the_first_sample_inside():
    verdict = _every_schedule("post", 323)
    assert verdict.outcome == "collision"
    assert verdict.reason == ("robot body hit an obstacle at t = 32.3 s, "
                              "(u, v) = (1.292, 0.000)")
    # Independently: the first logged pose whose disk overlaps the post.
    log = _log("post")
    clearance = ObstacleField(WORLDS["post"][0].obstacles).signed_distances(
        log["poses"][:, :2]) - log["radius"]
    assert np.flatnonzero(clearance < 0.0)[0] == 323


@pytest.mark.parametrize("name, radius, decisive", [
    ("fig8_start0", 0.4251, 567), ("noisy_seed0", 0.3546, 1383)])
def test_a_graze_of_a_fraction_of_a_millimetre_is_a_collision(
        name, radius, decisive):
    """Real paper and noisy logs judged for a body just wider than their
    closest approach: the first overlap is 0.13 mm deep, and it is a
    collision at that very tick."""
    log = _log(name)
    centre = ObstacleField(WORLDS[name][0].obstacles).signed_distances(
        log["poses"][:, :2])
    assert 0.0 < radius - centre[decisive] < 0.0002
    assert (centre[:decisive] >= radius).all()
    verdict = _every_schedule(name, decisive, radius=radius)
    assert verdict.outcome == "collision"
    u, v = log["poses"][decisive, :2]
    assert f"({u:.3f}, {v:.3f})" in verdict.reason


# (log, the deciding tick, outcome, the verdict's whole reason)
DECIDED = [
    # A paper run is reached on the truth.
    ("fig8_start0", 1896, "reached",
     "object reached at t = 189.6 s, (u, v) = (3.030, 5.464), true "
     "distance to it 0.047 m"),
    # Random world 397: after t = 3.7 s the robot never gets 1 cm closer
    # than its best, and never comes back to an old pose (no loop): the
    # no-progress rule decides at the first sample 400 s later.
    ("no_progress_seed397", 4037, "stuck",
     "no progress towards the object for 400 s at t = 403.7 s, (u, v) = "
     "(1.583, 1.603); closest was 1.533 m"),
]


@pytest.mark.parametrize(
    "name, decisive, outcome, reason", DECIDED,
    ids=["paper_run_reached", "wandering_stuck_by_no_progress"])
def test_a_recorded_run_is_decided_at_its_tick_with_its_reason(
        name, decisive, outcome, reason):
    verdict = _every_schedule(name, decisive)
    assert verdict.outcome == outcome
    assert verdict.reason == reason


def test_a_noisy_run_whose_planner_believes_it_arrived_is_missed():
    verdict = _every_schedule("noisy_seed0", 1851)
    assert verdict.outcome == "missed"
    assert "the planner believes it reached the object at t = 185.1 s" \
        in verdict.reason
    assert "the true robot is 0.118 m from it" in verdict.reason
    log = _log("noisy_seed0")
    assert log["modes"][1851] == Mode.GOAL_REACHED
    assert (log["modes"][:1851] != Mode.GOAL_REACHED).all()
    assert math.dist(log["poses"][1851, :2], log["goal"]) == pytest.approx(
        0.118, abs=5e-4)


def test_the_tolerance_is_what_separates_reached_from_missed():
    verdict, _ = _decide("noisy_seed0", [], goal_tolerance=0.119)
    assert verdict.outcome == "reached"
    verdict, _ = _decide("noisy_seed0", [], goal_tolerance=0.117)
    assert verdict.outcome == "missed"


def test_going_round_a_closed_ring_is_stuck_by_the_loop_rule():
    verdict = _every_schedule("ring", 3035)
    assert verdict.outcome == "stuck"
    assert verdict.reason.startswith(
        "going round a loop: back at the pose held at t = 72.0 s (232 s "
        "earlier)")
    assert "at t = 303.5 s, (u, v) = (2.851, 1.745)" in verdict.reason


def test_a_collision_before_the_planner_stops_wins():
    """The paper log judged with a post on its path just before the goal:
    the collision comes first, the GOAL_REACHED sample later is never
    reached."""
    log = _log("fig8_start0")
    u, v = log["poses"][1800, :2]
    post = Circle(center=[float(u), float(v)], radius=0.01)
    verdict, _ = _decide("fig8_start0", [], obstacles=[post])
    first = int(np.flatnonzero(np.hypot(log["poses"][:, 0] - u,
                                        log["poses"][:, 1] - v) < 0.21)[0])
    assert verdict.outcome == "collision"
    assert _tick(verdict, log) == first < 1800


# --- The stuck rules that real runs rarely reach: made-up logs ---------

def _feed(times, poses, modes, goal=(10.0, 0.0)):
    return Feed(times, poses, modes, goal)


def _schedules(total, decisive):
    return batch_schedules(total, decisive)


def _all_agree(make_feed, total, decisive, stuck=None):
    for schedule in _schedules(total, decisive):
        feed = make_feed()
        verdict = judge_in_batches(feed, schedule, stuck=stuck).verdicts[0]
        assert verdict.end_time == pytest.approx(feed.times[decisive]), (
            schedule[:3], verdict)
    return verdict


def test_spin_of_more_than_one_turn_is_stuck_at_the_exact_tick():
    times = np.arange(1, 601) * 0.1
    omega = 0.24  # v_c / b
    poses = np.column_stack((np.ones_like(times), np.ones_like(times),
                             omega * times))
    modes = np.full(len(times), int(Mode.SELF_ROTATION_CW))
    # The turn began at the first pose (t = 0.1 s); stuck at the first
    # sample past one turn and 30°.
    limit = 2 * math.pi + math.radians(30.0)
    decisive = int(np.flatnonzero(omega * (times - times[0]) > limit)[0])
    verdict = _all_agree(lambda: _feed(times, poses, modes), len(times),
                         decisive)
    assert verdict.outcome == "stuck" and "spinning" in verdict.reason


def test_no_progress_for_the_window_is_stuck_at_the_exact_tick():
    """Straight away from the object at 4 cm/s: never back at a pose (no
    loop), never turning (no spin); stuck once 400 s pass without the
    best distance improving."""
    times = np.arange(0, 4200) * 0.1
    poses = np.column_stack((-0.04 * times, np.zeros_like(times),
                             np.full_like(times, math.pi)))
    modes = np.full(len(times), int(Mode.MOTION_TRACKING))
    window = StuckRule().window
    decisive = int(np.flatnonzero(times - times[0] > window)[0])
    verdict = _all_agree(lambda: _feed(times, poses, modes), len(times),
                         decisive)
    assert verdict.outcome == "stuck"
    assert verdict.reason.startswith(
        "no progress towards the object for 400 s at t = 400.1 s")


def test_circling_the_same_loop_is_stuck_after_one_lap():
    radius, speed = 0.6, 0.04
    lap = 2 * math.pi * radius / speed
    times = np.arange(1, 4001) * 0.1
    phase = speed * times / radius
    poses = np.column_stack((radius * np.cos(phase), radius * np.sin(phase),
                             phase + math.pi / 2))
    modes = np.full(len(times), int(Mode.OBSTACLE_AVOIDANCE))
    verdict = judge_in_batches(_feed(times, poses, modes),
                               list(range(50, 4000, 50))).verdicts[0]
    assert verdict.outcome == "stuck" and "going round a loop" in \
        verdict.reason
    # The start is the closest point: decided after one lap, less the
    # loop_distance (3 cm) of arc.
    assert lap - 0.03 / speed - 0.6 < verdict.end_time < lap + 0.6


def test_one_turn_then_leaving_is_not_stuck():
    omega, speed = 0.24, 0.04
    turn = 2 * math.pi / omega
    times = np.arange(1, 3001) * 0.1
    theta = np.minimum(omega * times, 2 * math.pi)
    moving = np.maximum(times - turn, 0.0)
    poses = np.column_stack((1.0 + speed * moving, np.ones_like(times),
                             theta))
    modes = np.where(times <= turn, int(Mode.SELF_ROTATION_CW),
                     int(Mode.MOTION_TRACKING))
    assert judge_in_batches(_feed(times, poses, modes), [1, 50, 100]
                            ).verdicts[0].outcome is None


def test_circles_that_move_on_are_not_a_loop():
    radius, speed, drift = 0.6, 0.04, 0.004
    times = np.arange(1, 4001) * 0.1
    phase = speed * times / radius
    poses = np.column_stack((radius * np.cos(phase) + drift * times,
                             radius * np.sin(phase), phase + math.pi / 2))
    modes = np.full(len(times), int(Mode.OBSTACLE_AVOIDANCE))
    feed = _feed(times, poses, modes, goal=(100.0, 0.0))
    assert judge_in_batches(feed, list(range(50, 4000, 50))
                            ).verdicts[0].outcome is None


def test_standing_still_is_stuck_after_loop_after():
    times = np.arange(1, 1001) * 0.1
    poses = np.tile([1.0, 1.0, 0.3], (len(times), 1))
    modes = np.full(len(times), int(Mode.MOTION_TRACKING))
    verdict = judge_in_batches(_feed(times, poses, modes),
                               list(range(50, 1000, 50))).verdicts[0]
    assert verdict.outcome == "stuck"
    assert verdict.end_time == pytest.approx(StuckRule().loop_after, abs=0.6)


def test_two_robots_touching_is_a_collision_for_both():
    """Made-up head-on logs: the first tick at which the disks overlap."""
    times = np.arange(0, 400) * 0.1
    a = np.column_stack((0.04 * times, np.zeros_like(times),
                         np.zeros_like(times)))
    b = np.column_stack((3.0 - 0.04 * times, np.zeros_like(times),
                         np.full_like(times, math.pi)))
    modes = np.full(len(times), int(Mode.MOTION_TRACKING))
    decisive = int(np.flatnonzero(b[:, 0] - a[:, 0] < 0.4)[0])
    for schedule in _schedules(len(times), decisive):
        feeds = [Feed(times, a, modes, (3.0, 0.0), name="a"),
                 Feed(times, b, modes, (0.0, 0.0), name="b")]
        verdicts = judge_in_batches(feeds, schedule).verdicts
        for verdict, other in zip(verdicts, "ba"):
            assert verdict.outcome == "collision"
            assert verdict.end_time == pytest.approx(times[decisive])
            assert f"hit robot {other!r}" in verdict.reason
