"""SceneGraphSonarRing's cull of beam queries: the same readings as without
it, and it does skip queries."""

import math

import numpy as np

from drake_adaptive import Scenario, SceneGraphSonarRing, load_scenario

from conftest import PAPER, SCENARIOS
from scene_query import world_query


class _Counting(SceneGraphSonarRing):
    def __init__(self, *, cull, **kwargs):
        super().__init__(**kwargs)
        self.cull, self.queries = cull, 0

    # Both culls (the per-ray planes and the beam origin's query) off
    # without ``cull``: the ray planes make most origin culls redundant.
    def _may_echo(self, around, u, v, c, s):
        may = super()._may_echo(around, u, v, c, s)
        return may if self.cull else np.ones_like(may)

    def _may_be_near(self, around, du, dv):
        return super()._may_be_near(around, du, dv) if self.cull else True

    def _near(self, query_object, point, threshold):
        self.queries += 1
        return super()._near(query_object, point, threshold)


def test_cull_changes_no_reading_and_skips_queries():
    rng = np.random.default_rng(4)
    skipped = total = 0
    for name in PAPER:
        scenario = load_scenario(SCENARIOS / f"{name}.yaml")
        query = world_query(scenario=scenario)
        culled = _Counting(cull=True, sonar=scenario.sonar)
        plain = _Counting(cull=False, sonar=scenario.sonar)
        lo, hi = np.min(scenario.starts, axis=0)[:2] - 1, np.max(
            [*np.asarray(scenario.starts)[:, :2], scenario.goal], axis=0) + 1
        for _ in range(150):
            pose = [*rng.uniform(lo, hi), rng.uniform(-math.pi, math.pi)]
            np.testing.assert_array_equal(culled.measure(query, pose),
                                          plain.measure(query, pose))
        assert culled.queries <= plain.queries
        skipped += plain.queries - culled.queries
        total += plain.queries
    assert skipped > 0.01 * total  # 481 of 5950 when written


def test_a_far_obstacle_costs_one_query():
    from drake_adaptive.geometry.obstacles import Circle
    scenario = Scenario(obstacles=[Circle(center=[50.0, 0.0], radius=1.0)])
    ring = _Counting(cull=True)
    assert (ring.measure(world_query(scenario=scenario), [0.0, 0.0, 0.0])
            == ring.sonar.max_range).all()
    assert ring.queries == 1
