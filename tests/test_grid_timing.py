"""The grid-search timing (benchmarks/grid_timing.py) times the searches a
real run made, and leaves the planner as it found it."""

import os

from drake_adaptive.benchmarks.grid_timing import (
    median_search_ms, recorded_searches)
from drake_adaptive.benchmarks.barn import run_barn_world
from drake_adaptive.planners import extended

DATA = os.path.join(os.path.dirname(__file__), "data", "barn")


def test_searches_of_a_run_are_recorded_and_timed():
    original = extended.plan_path
    with recorded_searches() as calls:
        row = run_barn_world(DATA, 0, planner="extended",
                             check_reachability=False)
    assert extended.plan_path is original
    assert row.outcome == "reached", row.reason
    # At least one search a second of the run (the replan period).
    assert len(calls) >= int(row.sim_time)
    assert median_search_ms(calls[:5], repeats=1) > 0.0
