"""Every public entry point under every kind of wrong value: each argument
of each callable (and each field of each parameter group, used where it is
read) is given text, None, a negative number, NaN, infinity, a 2-list, a
bare object, True, 0, an empty mapping and a list of text, one at a time,
the other arguments valid. The call either works (many of these values are
valid somewhere: 0 for a gain, None for an optional argument) or raises
``TypeError``/``ValueError`` whose message names the argument (or, for
text given as a path or name, the text itself). Nothing else escapes: no
``AttributeError`` about an internal name, no pybind signature dump, no
``SystemExit`` (a Drake check that would end the caller's program).
tests/test_api_arguments.py holds the cases one by one, with their exact
messages; this is the net under them, for cases nobody listed."""

import dataclasses
import warnings

import pytest
from pydrake.systems.framework import DiagramBuilder

import drake_adaptive as da
from drake_adaptive.loop.judge import JudgeCriteria
from drake_adaptive.systems.noise import NoiseParams

from api_calls import (
    GOAL, START, a_logged_diagram, bare_plant, multibody_robot, robot,
    shipped_robot_plant)

WRONG = {"text": "xy", "none": None, "negative": -1.0, "nan": float("nan"),
         "inf": float("inf"), "2-list": [1.0, 2.0], "object": object(),
         "true": True, "zero": 0, "mapping": {}, "text-list": ["a", "b", "c"]}


def _scenario():
    return da.Scenario(name="free", goal=GOAL, starts=[START], t_max=1.0)


def _simulate_robots(**kw):
    diagram, r = a_logged_diagram()
    return da.simulate_robots(**{**dict(diagram=diagram, robots=[r],
                                        t_max=0.5), **kw})


def _setter(method, **kw):
    diagram, r = a_logged_diagram()
    default = dict(context=diagram.CreateDefaultContext())
    default.update({"set_start": dict(pose=START), "set_goal": dict(
        goal=GOAL)}.get(method, {}))
    return getattr(r, method)(**{**default, **kw})


def _fields(kind):
    return [f.name for f in dataclasses.fields(kind)]


# name: (call taking the one argument by keyword, the arguments probed)
TARGETS = {
    "add_adaptive_robot": (robot, [
        "name", "start", "goal", "scene_graph", "obstacles", "robot",
        "sonar", "planner", "controller", "noise", "log", "color", "kind",
        "plant", "chassis", "wheel_joints", "wheel_radius", "drive", "hold",
        "default_pose", "sonar_height"]),
    "add_adaptive_robot(plant=...)": (multibody_robot, [
        "chassis", "wheel_joints", "drive", "hold", "sonar_height",
        "default_pose", "robot", "sonar", "model_instance"]),
    "simulate": (lambda **kw: da.simulate(**{**dict(scenario=_scenario()),
                                             **kw}),
                 ["scenario", "start_index", "t_max", "stuck", "diagram",
                  "criteria", "robot", "simulator_config", "meshcat",
                  "context", "on_time"]),
    "simulate_robots": (_simulate_robots, [
        "diagram", "robots", "t_max", "obstacles", "stuck", "check_period",
        "criteria", "simulator_config", "context"]),
    "build_diagram": (lambda **kw: da.build_diagram(**{
        **dict(scenario=_scenario()), **kw}),
        ["scenario", "start_index", "log", "robot", "meshcat"]),
    "linearize_tracking_loop": (lambda **kw: da.linearize_tracking_loop(**{
        **dict(pose=START, reference=[0.1, 0.0]), **kw}),
        ["pose", "reference", "mode", "integrals", "applied", "robot",
         "controller", "planner"]),
    "load_scenario": (da.load_scenario, ["path"]),
    "Scenario": (lambda **kw: da.validate_scenario(da.Scenario(**{
        **dict(name="s", goal=GOAL, starts=[START]), **kw})),
        ["name", "description", "goal", "starts", "obstacles", "t_max",
         "workspace", "robot", "sonar", "planner", "controller"]),
    "Circle": (lambda **kw: robot(obstacles=[da.Circle(**{
        **dict(center=[1, 1], radius=0.2), **kw})]), ["center", "radius"]),
    "Box": (lambda **kw: robot(obstacles=[da.Box(**{
        **dict(center=[1, 1], size=[0.2, 0.2]), **kw})]),
        ["center", "size", "angle"]),
    "Polygon": (lambda **kw: robot(obstacles=[da.Polygon(**kw)]),
                ["vertices"]),
    "SonarRing": (lambda **kw: da.SonarRing(**kw), ["obstacles", "sonar"]),
    "SceneGraphSonarRing": (lambda **kw: da.SceneGraphSonarRing(**kw), [
        "sonar", "excluded_geometries", "height", "tolerance",
        "max_iterations"]),
    "AdaptivePathPlanner": (lambda **kw: da.AdaptivePathPlanner(**kw),
                            ["params", "sonar", "robot"]),
    "make_planner": (lambda **kw: da.make_planner(**{
        **dict(kind="extended"), **kw}), ["kind", "params", "sonar", "robot"]),
    "DifferentialDrivePlant": (lambda **kw: da.DifferentialDrivePlant(**kw),
                               ["robot", "period", "initial_pose"]),
    "PIController": (lambda **kw: da.PIController(**kw),
                     ["controller", "robot", "planner"]),
    "RobotBodyGeometry": (lambda **kw: da.RobotBodyGeometry(**{
        **dict(scene_graph=shipped_robot_plant()[2], name="b"), **kw}),
        ["scene_graph", "name", "robot", "color"]),
    "StuckRule": (lambda **kw: da.simulate(_scenario(),
                                           stuck=da.StuckRule(**kw)),
                  _fields(da.StuckRule)),
    "JudgeCriteria": (lambda **kw: da.simulate(
        _scenario(), criteria=JudgeCriteria(**kw)),
        ["goal_tolerance", "body_radius", "body_height", "barn_goal_radius",
         "barn_time_limit", "max_substep"]),
    "ControllerParams": (lambda **kw: da.PIController(
        controller=da.ControllerParams(**kw)), _fields(da.ControllerParams)),
    "RobotParams": (lambda **kw: da.DifferentialDrivePlant(
        robot=da.RobotParams(**kw)), _fields(da.RobotParams)),
    "SonarParams": (lambda **kw: da.SonarRing(sonar=da.SonarParams(**kw)),
                    _fields(da.SonarParams)),
    "PlannerParams": (lambda **kw: da.make_planner(
        "extended", params=da.PlannerParams(**kw)), _fields(da.PlannerParams)),
    "NoiseParams": (lambda **kw: robot(noise=NoiseParams(**kw)),
                    _fields(NoiseParams)),
    "WheelDriveParams": (lambda **kw: multibody_robot(
        drive=da.WheelDriveParams(**kw)), _fields(da.WheelDriveParams)),
    "add_floor": (lambda **kw: da.add_floor(bare_plant()[0], **kw),
                  ["friction", "bounds"]),
    "add_robot_model": (lambda **kw: da.add_robot_model(bare_plant()[0],
                                                        **kw), ["name"]),
    "add_obstacles": (lambda **kw: da.add_obstacles(bare_plant()[0], **{
        **dict(obstacles=[da.Circle(center=[1, 1], radius=0.2)]), **kw}),
        ["obstacles", "height", "prefix"]),
    "add_scenario_world": (lambda **kw: da.add_scenario_world(
        DiagramBuilder(), **{**dict(scenario=_scenario()), **kw}),
        ["scenario", "height", "plant", "scene_graph", "time_step",
         "finalize"]),
    "add_sdf_world": (lambda **kw: da.add_sdf_world(DiagramBuilder(), **{
        **dict(path=da.sdf_world_path()), **kw}),
        ["path", "plant", "scene_graph", "time_step", "finalize"]),
    "write_sdf": (lambda **kw: da.write_sdf(**{**dict(
        obstacles=[da.Circle(center=[1, 1], radius=0.2)], path="w.sdf"),
        **kw}), ["obstacles", "path", "model_name", "height"]),
    "sdf_world_path": (da.sdf_world_path, ["name"]),
    "AdaptiveRobot.set_start": (lambda **kw: _setter("set_start", **kw),
                                ["context", "pose"]),
    "AdaptiveRobot.set_goal": (lambda **kw: _setter("set_goal", **kw),
                               ["context", "goal"]),
    "AdaptiveRobot.set_params": (lambda **kw: _setter("set_params", **kw),
                                 ["context", "planner", "sonar",
                                  "controller", "robot"]),
    "AdaptiveRobot.tunables": (lambda **kw: _setter("tunables", **kw),
                               ["context"]),
}


def _outcome(call, argument, value):
    """None when the call works or names ``argument``; else what went
    wrong."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            call(**{argument: value})
    except (TypeError, ValueError) as e:
        text = str(e)
        if argument in text or argument.replace("_", " ") in text or (
                isinstance(value, str) and value in text):
            return None
        return f"{type(e).__name__} without the argument: {text[:200]}"
    except SystemExit as e:
        return f"SystemExit: {e}"
    except Exception as e:
        return f"{type(e).__name__}: {str(e)[:200]}"
    return None


@pytest.mark.parametrize("target", sorted(TARGETS))
def test_no_wrong_value_escapes_unnamed(target, tmp_path, monkeypatch):
    # write_sdf and friends write where they are told: here, not the tree.
    monkeypatch.chdir(tmp_path)
    call, arguments = TARGETS[target]
    wrong = []
    for argument in arguments:
        for kind, value in WRONG.items():
            problem = _outcome(call, argument, value)
            if problem:
                wrong.append(f"{target}({argument}={kind}): {problem}")
    assert not wrong, "\n".join(wrong)


def test_the_probe_sees_an_unnamed_error(monkeypatch):
    """The net holds: an argument whose check is gone is caught."""
    assert _outcome(lambda **kw: [].index(**kw), "value", 3) is not None
    assert _outcome(lambda **kw: None, "value", 3) is None

    def leaks(**kw):
        raise SystemExit(1)
    assert _outcome(leaks, "value", 3).startswith("SystemExit")
