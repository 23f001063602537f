"""The additions of the ``extended`` planner, each alone."""

import dataclasses
import math

import pytest

from drake_adaptive.mode import Mode
from drake_adaptive.params import PlannerParams, SonarParams
from drake_adaptive.planners.extended import (
    ExtendedMemory, ExtendedPlanner, gap_safety_distance, goal_side_turn,
    tangent_view)
from drake_adaptive.planners.paper import LEFT_TURN, RIGHT_TURN

D_E = 0.65
OFF = dict(hit_memory=False, tangent_leave=False, adaptive_d_s=False,
           goal_side=False, echo_map=False,
           reverse_after=0.0)


def test_gap_safety_distance():
    p, s = PlannerParams(), SonarParams()
    free = [D_E] * 8
    assert gap_safety_distance(free, p, s) == p.d_s
    # One side only: the paper's d_s.
    assert gap_safety_distance([0.1] + [D_E] * 7, p, s) == p.d_s
    # s1 and s8 (straight left and right) 0.12 m from the body: centred,
    # 0.12 m each side.
    both = [0.12] + [D_E] * 6 + [0.12]
    assert gap_safety_distance(both, p, s) == pytest.approx(0.12)
    # Wide gap: never above d_s. Tight gap: never below d_s_min.
    assert gap_safety_distance([0.4] + [D_E] * 6 + [0.4], p, s) == p.d_s
    assert gap_safety_distance([0.01] + [D_E] * 6 + [0.01], p, s) == (
        p.d_s_min)
    # squeeze_guard: an echo beside the robot already nearer than d_s_min
    # gives the paper's d_s back, however wide the other side.
    guard = PlannerParams(squeeze_guard=True)
    assert gap_safety_distance([0.01] + [D_E] * 6 + [0.01], guard, s) == (
        p.d_s)
    lopsided = [0.04] + [D_E] * 6 + [0.2]
    assert gap_safety_distance(lopsided, p, s) == pytest.approx(0.12)
    assert gap_safety_distance(lopsided, guard, s) == p.d_s
    # The front pair looks ahead, not beside: it does not narrow the gap.
    assert gap_safety_distance(
        [D_E] * 3 + [0.05, 0.05] + [D_E] * 3, p, s) == p.d_s


def test_tangent_view_needs_a_cone_on_the_object():
    p, s = PlannerParams(), SonarParams()
    free = [D_E] * 8
    # Object straight ahead, 3 m: seen, free, d_reach = 3 - (0.2 + 0.65).
    seen, d_reach = tangent_view((0.0, 0.0, 0.0), free, (3.0, 0.0), p, s)
    assert seen is True and d_reach == pytest.approx(3.0 - 0.85)
    # Object behind: no cone holds it.
    assert tangent_view((0.0, 0.0, 0.0), free, (-3.0, 0.0), p, s)[0] is None
    # An echo in the object's cone: not free.
    blocked = [D_E] * 3 + [0.3, 0.3] + [D_E] * 3
    assert tangent_view((0.0, 0.0, 0.0), blocked, (3.0, 0.0), p, s)[0] is (
        False)


def _step(planner, memory, pose, ranges, goal):
    return planner.step(memory, list(pose), list(ranges), list(goal))


def test_reverse_after_turns_back_once():
    p = PlannerParams(**dict(OFF, reverse_after=1.0))
    planner = ExtendedPlanner(params=p)
    goal = (0.0, 10.0)
    # Following with the obstacle on the left (t_r = 1), hit at d_ro = 5.
    memory = ExtendedMemory()
    ranges = [0.25] + [D_E] * 7
    memory, mode, _ = _step(planner, memory, (0.0, 5.0, 0.0),
                            [D_E, D_E, D_E, 0.2, 0.2, D_E, D_E, D_E], goal)
    assert mode == Mode.OBSTACLE_AVOIDANCE and memory.d_hit == 5.0
    t_r = memory.paper.t_r
    memory, _, _ = _step(planner, memory, (0.0, 5.5, -math.pi / 2), ranges,
                         goal)
    assert memory.paper.t_r == t_r and not memory.reversed
    memory, _, _ = _step(planner, memory, (0.0, 3.9, -math.pi / 2), ranges,
                         goal)
    assert memory.reversed and memory.paper.t_r == 1 - t_r
    memory, _, _ = _step(planner, memory, (0.0, 2.0, -math.pi / 2), ranges,
                         goal)
    assert memory.paper.t_r == 1 - t_r  # once per avoidance

    off = ExtendedPlanner(params=PlannerParams(**OFF))
    m = ExtendedMemory()
    m, _, _ = _step(off, m, (0.0, 5.0, 0.0),
                    [D_E, D_E, D_E, 0.2, 0.2, D_E, D_E, D_E], goal)
    m, _, _ = _step(off, m, (0.0, 2.0, -math.pi / 2), ranges, goal)
    assert m.paper.t_r == t_r


def test_hit_memory_flips_at_a_toured_hit_point():
    p = PlannerParams(**dict(OFF, hit_memory=True))
    planner = ExtendedPlanner(params=p)
    goal = (10.0, 0.0)
    front = [D_E, D_E, D_E, 0.2, 0.2, D_E, D_E, D_E]
    memory, _, _ = _step(planner, ExtendedMemory(), (0.0, 0.0, 0.0), front,
                         goal)
    t_r = memory.paper.t_r
    side = [0.25] + [D_E] * 7 if t_r == 1 else [D_E] * 7 + [0.25]
    memory, _, _ = _step(planner, memory, (0.0, 1.5, 0.0), side, goal)
    assert memory.hits == ((0.0, 0.0, t_r),)
    memory, _, _ = _step(planner, memory, (0.1, 0.1, 0.0), side, goal)
    assert memory.paper.t_r == 1 - t_r


def test_switches_are_dataclass_fields_with_defaults_on():
    fields = {f.name: f.default for f in dataclasses.fields(PlannerParams)}
    assert fields["hit_memory"] and fields["tangent_leave"]
    assert fields["adaptive_d_s"] and fields["reverse_after"] > 0.0


def test_goal_side_picks_the_free_gap_nearest_the_object():
    s = SonarParams()
    goal = (3.0, 0.0)  # straight ahead of a robot at the origin heading +u
    # Body angles s1..s8: +90, +50, +30, +10, -10, -30, -50, -90 (CCW).
    # Front pair blocked; a near echo straight left (s1) makes eq. (7) turn
    # right, but the free gap nearest the object is s3 (30° left); on the
    # right the nearest free beam is s8 (90°).
    ranges = [0.05, D_E, D_E, 0.2, 0.2, 0.5, 0.5, D_E]
    assert goal_side_turn((0.0, 0.0, 0.0), ranges, goal, s) == LEFT_TURN
    # Symmetric gaps tie: eq. (7) decides. No free beam: eq. (7) decides.
    tie = [D_E, D_E, 0.3, 0.2, 0.2, 0.3, D_E, D_E]
    assert goal_side_turn((0.0, 0.0, 0.0), tie, goal, s) is None
    assert goal_side_turn((0.0, 0.0, 0.0), [0.3] * 8, goal, s) is None

    def t_r_at_hit(goal_side):
        planner = ExtendedPlanner(params=PlannerParams(
            **dict(OFF, goal_side=goal_side)))
        memory, mode, _ = _step(planner, ExtendedMemory(), (0.0, 0.0, 0.0),
                                ranges, goal)
        assert mode == Mode.OBSTACLE_AVOIDANCE
        return memory.paper.t_r

    assert t_r_at_hit(False) == RIGHT_TURN  # eq. (7): the heavier left
    assert t_r_at_hit(True) == LEFT_TURN


def test_a_step_never_changes_the_memory_it_was_given(paper_scenario_path,
                                                      monkeypatch):
    """``ExtendedMemory`` is frozen, and so is what it holds in practice:
    every step returns new memory, and the paper's ``PlannerMemory`` inside
    the memory it was handed (Drake's stored state) keeps its values. Seen
    failing with ``prev.mode = mode`` added after ``plan_step`` in
    ``_reactive_step`` (the stored memory written in place)."""
    import drake_adaptive as da

    given = []
    step = ExtendedPlanner.step

    def checked_step(self, memory, pose, ranges, goal):
        before = dict(vars(memory.paper))
        result = step(self, memory, pose, ranges, goal)
        given.append((memory, before))
        return result

    monkeypatch.setattr(ExtendedPlanner, "step", checked_step)
    scenario = dataclasses.replace(
        da.load_scenario(paper_scenario_path("fig7_four_squares")),
        planner_kind="extended")
    result = da.simulate(scenario, 0, t_max=200.0)
    assert result.outcome == "reached", result.reason
    modes = {before["mode"] for _, before in given}
    assert Mode.OBSTACLE_AVOIDANCE in modes, "the run never avoided"
    changed = [k for k, (memory, before) in enumerate(given)
               if vars(memory.paper) != before]
    assert not changed, f"steps {changed[:5]} changed their input memory"


def test_memory_but_is_dataclasses_replace():
    """``ExtendedMemory.but`` (the step's cheap replace) builds what
    ``dataclasses.replace`` builds, and refuses a field it does not
    have."""
    memory = ExtendedMemory(hits=((1.0, 2.0, 1),), speed=0.3)
    changes = dict(speed=0.1, looking=True, last_pose=(1.0, 2.0, 0.5))
    assert memory.but(**changes) == dataclasses.replace(memory, **changes)
    assert memory.speed == 0.3  # unchanged
    with pytest.raises(TypeError, match="spede"):
        memory.but(spede=0.1)
