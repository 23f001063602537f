"""The navground peer (optional extra): same worlds, same disk, same
outcome columns."""

import math
import os
import re

import pytest

pytest.importorskip("navground.sim")

from drake_adaptive.benchmarks.peers import (  # noqa: E402
    run_barn_peer, run_peer_crossing, simulate_peers)
from drake_adaptive.loop.judge import StuckRule  # noqa: E402
from drake_adaptive.geometry.obstacles import Box  # noqa: E402
from drake_adaptive.worlds.scenario import Scenario  # noqa: E402

DATA = os.path.join(os.path.dirname(__file__), "data", "barn")


def test_hl_on_a_barn_world():
    run = run_barn_peer(DATA, 2, "navground-hl", check_reachability=False)
    assert run.outcome == "reached", run.reason
    assert run.min_clearance > 0.0
    # Straight-ish at 0.4 m/s: the 10 m in well under a minute.
    assert run.sim_time < 60.0 and 9.9 < run.path_length < 12.0
    assert run.path[0] == pytest.approx([-2.25, 3.0])


def test_wall_edges_are_obstacles():
    # A box wall across the way, from a polygon's edges: the agent goes
    # round it, never through it. (HL does graze the corner by about 1 mm
    # even with its 2 cm safety margin: the judge calls that a collision.)
    scenario = Scenario(name="wall", goal=[0.0, 3.0],
                        starts=[[0.0, 0.0, math.pi / 2]],
                        obstacles=[Box(center=[0.0, 1.5],
                                       size=[1.0, 0.2])], t_max=120.0)
    (result,) = simulate_peers("navground-hl", scenario,
                               [(scenario.starts[0], scenario.goal)])
    assert result.outcome in ("reached", "collision")
    assert result.min_clearance > -0.02
    points = result.poses[:, :2]
    assert max(abs(p[0]) for p in points) > 0.5
    assert not any(abs(u) < 0.5 and 1.4 < v < 1.6 for u, v in points)


def test_the_peer_is_judged_by_our_judge():
    """One judge for both (issue 19): a peer driven into a wall it cannot
    see is a collision of the swept body, reason and all; a peer boxed in
    is stuck by our StuckRule (its loop rule: standing still for
    ``loop_after``), not by a rule of its own."""
    wall = Box(center=[0.0, 1.0], size=[3.0, 0.1])
    scenario = Scenario(name="blind", goal=[0.0, 3.0],
                        starts=[[0.0, 0.0, math.pi / 2]], t_max=60.0)
    # The agent senses no obstacle; the judge's world has the wall.
    (result,) = simulate_peers("navground-hl", scenario,
                               [(scenario.starts[0], scenario.goal)],
                               world_obstacles=[wall])
    assert result.outcome == "collision", result.reason
    assert result.reason.startswith("robot body hit an obstacle at t = ")
    # First contact of the swept disk (its edge at the wall's face, v =
    # 0.95 - 0.2): within a 1 cm sub-step, not at the next 4 cm sample.
    v = float(re.search(r", (-?[0-9.]+)\) \(swept", result.reason)[1])
    assert 0.745 <= v <= 0.76
    assert result.min_clearance < 0.0
    ring = [Box(center=[0.0, 0.6], size=[1.6, 0.1]),
            Box(center=[0.0, -0.6], size=[1.6, 0.1]),
            Box(center=[0.75, 0.0], size=[0.1, 1.3]),
            Box(center=[-0.75, 0.0], size=[0.1, 1.3])]
    boxed = Scenario(name="boxed", goal=[0.0, 3.0],
                     starts=[[0.0, 0.0, math.pi / 2]], obstacles=ring,
                     t_max=300.0)
    (result,) = simulate_peers("navground-hl", boxed,
                               [(boxed.starts[0], boxed.goal)],
                               stuck=StuckRule(loop_after=20.0))
    assert result.outcome == "stuck", result.reason
    assert "going round a loop" in result.reason
    assert result.sim_time < 40.0


def test_crossing_rows():
    rows = run_peer_crossing(2, 0, 1, "navground-hl")
    assert [r.world for r in rows] == ["crossing_2r_0of1/r0",
                                       "crossing_2r_0of1/r1"]
    assert all(r.outcome in ("reached", "collision", "stuck", "timeout")
               for r in rows)
    assert all(math.isfinite(r.min_clearance) for r in rows)


def test_the_peers_own_tolerance_cannot_make_it_reached():
    """The peer stops when its task's tolerance (ours: the planner's
    goal_tolerance) says so; whether that is ``reached`` is the judge's
    criteria: 1 m short is ``missed``, as for our planners."""
    scenario = Scenario(name="open", goal=[0.0, 3.0],
                        starts=[[0.0, 0.0, math.pi / 2]], t_max=60.0)
    scenario.planner.goal_tolerance = 1.0
    (result,) = simulate_peers("navground-hl", scenario,
                               [(scenario.starts[0], scenario.goal)])
    assert result.outcome == "missed", result.reason
    assert result.goal_miss == pytest.approx(1.0, abs=0.05)
    assert result.barn_success  # within BARN's 1 m, no collision


def test_the_peers_wall_time_counts_what_ours_counts(monkeypatch):
    """A peer's row times the world's reading and its reachability too, as
    our planners' rows do (barn_inputs.barn_run), so that the two wall
    times compare: 0.3 s spent reading the world must be in it."""
    import time
    from drake_adaptive.benchmarks import barn_inputs
    from drake_adaptive.benchmarks.compare import run_random_seed
    from drake_adaptive.worlds import reachability
    read, decide = barn_inputs.load_barn_inputs, reachability.reachability

    def slow_read(*args):
        time.sleep(0.3)
        return read(*args)

    def slow_decide(*args, **kwargs):
        time.sleep(0.3)
        return decide(*args, **kwargs)
    monkeypatch.setattr(barn_inputs, "load_barn_inputs", slow_read)
    monkeypatch.setattr(reachability, "reachability", slow_decide)
    run = run_barn_peer(DATA, 2, "navground-hl", check_reachability=False)
    assert run.outcome == "reached", run.reason
    assert run.wall_time >= 0.3
    run = run_random_seed(0, "navground-hl")
    assert run.outcome != "error", run.reason
    assert run.wall_time >= 0.3


def test_the_peer_sees_disks_within_its_range_only():
    """navground hands a behaviour every disk of the world unless its
    state estimation updates static obstacles; the peer's is bounded to
    SENSING_RANGE like its docstring says (a disk 3 m away is not seen, one
    0.8 m away is)."""
    from navground import sim
    from drake_adaptive.benchmarks.peers import SENSING_RANGE, _agent
    scenario = Scenario(name="range", goal=[6.0, 0.0],
                        starts=[[0.0, 0.0, 0.0]], t_max=10.0)
    world = sim.World()
    world.add_obstacle(sim.Obstacle(position=(0.8, 0.5), radius=0.1))
    world.add_obstacle(sim.Obstacle(position=(3.0, -0.5), radius=0.1))
    agent = _agent("navground-hl", scenario, scenario.starts[0],
                   scenario.goal)
    world.add_agent(agent)
    world.run(steps=1, time_step=0.1)
    seen = agent.behavior.environment_state.static_obstacles
    assert SENSING_RANGE < 2.5
    assert [tuple(o.position) for o in seen] == [(0.8, 0.5)]


@pytest.mark.parametrize("position, seen", [
    ((1.3, 0.0), False), ((0.0, -1.3), False),
    ((0.95, 0.95), True), ((-0.97, 0.97), True),
    ((0.9, 0.0), True), ((1.5, 1.5), False)])
def test_the_peers_range_is_a_square_as_its_docstring_says(position, seen):
    """``BoundedStateEstimation`` senses disks in the square of
    ±SENSING_RANGE: one 1.3 m ahead is not seen, one 1.34-1.37 m away on
    a diagonal is (up to √2 · 1 m = 1.41 m), as the peer's docstring and
    docs/comparison/README.md say."""
    from navground import sim
    from drake_adaptive.benchmarks.peers import SENSING_RANGE, _agent
    assert SENSING_RANGE == 1.0
    scenario = Scenario(name="square", goal=[0.0, 6.0],
                        starts=[[0.0, 0.0, 0.0]], t_max=10.0)
    world = sim.World()
    world.add_obstacle(sim.Obstacle(position=position, radius=0.02))
    agent = _agent("navground-hl", scenario, scenario.starts[0],
                   scenario.goal)
    world.add_agent(agent)
    world.run(steps=1, time_step=0.1)
    got = agent.behavior.environment_state.static_obstacles
    assert (len(got) == 1) is seen, (position, math.hypot(*position))


def test_a_wrapped_peer_heading_is_unwrapped_for_the_judge():
    """navground's orientation may jump by 2π where ours counts turns; the
    log keeps the branch nearest the last heading, so the judge reads the
    small turn the agent drove (a 2π jump would be refused as a whole
    turn between samples)."""
    import types
    from drake_adaptive.benchmarks import peers
    log = peers._Logs([0.0, 0.0, 3.1], [5.0, 0.0])
    agent = types.SimpleNamespace(
        position=(0.01, 0.0), orientation=-3.1,
        task=types.SimpleNamespace(done=lambda: False))
    original = peers._wheel_speeds
    try:
        peers._wheel_speeds = lambda a: [0.0, 0.0]
        log.add(0.1, agent)
    finally:
        peers._wheel_speeds = original
    assert log.poses[-1][2] == pytest.approx(2.0 * math.pi - 3.1)
