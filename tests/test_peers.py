"""The navground peer (optional extra): same worlds, same disk, same
outcome columns."""

import math
import os

import pytest

pytest.importorskip("navground.sim")

from drake_adaptive.benchmarks.peers import (  # noqa: E402
    _Track, run_barn_peer, run_peer_crossing, simulate_peers)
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
    (track,) = simulate_peers("navground-hl", scenario,
                              [(scenario.starts[0], scenario.goal)])
    assert track.outcome in ("reached", "collision")
    assert track.min_clearance > -0.02
    assert max(abs(p[0]) for p in track.points) > 0.5
    assert not any(abs(u) < 0.5 and 1.4 < v < 1.6 for u, v in track.points)


def test_track_judges_overlap_and_stall():
    track = _Track([10.0, 0.0], 0.05)
    track.record(0.1, [0.0, 0.0], 0.3)
    track.record(0.2, [0.1, 0.0], -0.001)
    assert track.outcome == "collision" and track.time == 0.2
    stalled = _Track([10.0, 0.0], 0.05)
    for k in range(700):
        stalled.record(0.1 * k, [0.0, 0.0], 1.0)
    assert stalled.outcome == "stuck"


def test_crossing_rows():
    rows = run_peer_crossing(2, 0, 1, "navground-hl")
    assert [r.world for r in rows] == ["crossing_2r_0of1/r0",
                                       "crossing_2r_0of1/r1"]
    assert all(r.outcome in ("reached", "collision", "stuck", "timeout")
               for r in rows)
    assert all(math.isfinite(r.min_clearance) for r in rows)
