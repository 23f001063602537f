"""A body that is not 0.2 m, wherever the judge and ``extended`` read it:
the judge's criteria (``JudgeCriteria.for_robot``), and in ``extended``
the map's path (``plan_path``), the corridor of ``way_is_clear`` and the
reach of the blind echoes the stopping rule brakes for. Each test fails
under the mutant that fixes the body at 0.2 m in that one place."""

import math

import numpy as np
import pytest

from drake_adaptive.loop.judge import JudgeCriteria
from drake_adaptive.params import RobotParams, SonarParams
from drake_adaptive.planners import extended
from drake_adaptive.planners.extended import CELL_SPREAD, ExtendedPlanner

from judge_feed import Feed, judge_in_batches

D_E = 0.65
BODY = 0.3
"""Neither the paper's 0.2 m nor the Jackal's 0.335 m."""


@pytest.mark.parametrize("body", [0.1, BODY, 0.335])
def test_the_judge_criteria_take_the_robots_body(body):
    criteria = JudgeCriteria.for_robot(RobotParams(body_radius=body))
    assert criteria.body_radius == body
    # Judged with it: a post whose edge passes 0.25 m from the centre
    # line is hit by a body of 0.3 m and missed by one of 0.2 m.
    from drake_adaptive.geometry.obstacles import Circle
    times = np.arange(0, 40) * 0.1
    poses = np.column_stack((0.1 * np.arange(40), np.zeros(40),
                             np.zeros(40)))
    post = Circle(center=[2.0, 0.3], radius=0.05)
    feed = Feed(times, poses, np.zeros(40), (9.0, 0.0), criteria=criteria)
    verdict = judge_in_batches(feed, [], obstacles=[post]).verdicts[0]
    assert (verdict.outcome == "collision") is (body > 0.25), verdict
    if body < 0.25:
        assert verdict.min_clearance == pytest.approx(0.25 - body, abs=1e-9)


def _spy(monkeypatch, name, record):
    """Wraps ``extended.<name>`` so that each call's arguments are kept."""
    real = getattr(extended, name)

    def spy(*args, **kwargs):
        record.append((args, kwargs))
        return real(*args, **kwargs)
    monkeypatch.setattr(extended, name, spy)


def _steps(body):
    """Three steps of an ``extended`` planner of radius ``body`` (its
    sonars at the rim) towards (5, 0), an echo ahead 0.4 m off s4."""
    planner = ExtendedPlanner(robot=RobotParams(body_radius=body),
                              sonar=SonarParams(mount_radius=body))
    memory = planner.initial_memory()
    ranges = [D_E] * 8
    ranges[3] = 0.4
    pose = [0.0, 0.0, 0.0]
    for _ in range(3):
        memory, _, _ = planner.step(memory, pose, ranges, [5.0, 0.0])
    return memory


def test_the_map_path_is_planned_for_the_robots_body(monkeypatch):
    calls = []
    _spy(monkeypatch, "plan_path", calls)
    _steps(BODY)
    assert calls
    assert {kwargs["body_radius"] for _, kwargs in calls} == {BODY}
    # Its margin is a multiple of the body too (map_margin R).
    from drake_adaptive.params import PlannerParams
    assert all(kwargs["margin"] == pytest.approx(
        PlannerParams().map_margin * BODY) for _, kwargs in calls)


def test_the_way_to_the_carrot_is_the_bodys_corridor(monkeypatch):
    calls = []
    _spy(monkeypatch, "way_is_clear", calls)
    _steps(BODY)
    assert calls
    assert {args[4] if len(args) > 4 else kwargs["half_width"]
            for args, kwargs in calls} == {BODY}


def test_blind_echoes_are_looked_for_within_the_bodys_reach(monkeypatch):
    calls = []
    _spy(monkeypatch, "_blind_array", calls)
    memory = _steps(BODY)
    assert len(memory.echoes) and calls
    reaches = [args[3] if len(args) > 3 else kwargs["reach"]
               for args, kwargs in calls]
    assert reaches == pytest.approx([BODY + CELL_SPREAD + D_E] * len(calls))


def test_way_is_clear_reads_its_half_width():
    """The corridor itself: an echo 0.25 m beside the way is outside a
    0.2 m body's corridor and inside a 0.3 m one's."""
    sonar = SonarParams(mount_radius=BODY)
    pose = (0.0, 0.0, 0.0)
    # The 50° sonar (cone 35-65°) reads an echo whose nearest place, at
    # the cone's 35° edge, is 0.25 m left of the line to an aim ahead.
    k = sonar.angles_deg.index(50.0)
    edge = math.radians(50.0 - sonar.beam_width_deg / 2.0)
    ranges = [D_E] * 8
    ranges[k] = 0.25 / math.sin(edge) - BODY
    assert not extended.way_is_clear(pose, ranges, (3.0, 0.0), sonar, BODY)
    assert extended.way_is_clear(pose, ranges, (3.0, 0.0), sonar, 0.2)
