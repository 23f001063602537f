"""Bad scenario files: each problem is one line naming the file, the field
and what is wrong; the API raises ScenarioValidationError, the CLI exits 2
without a traceback. docs/robustness.md lists these cases by their ids."""

import math
import subprocess
import sys

import pytest

from drake_adaptive.geometry.obstacles import Box, Circle, Polygon

from drake_adaptive.cli import main
from drake_adaptive.worlds.scenario import load_scenario
from drake_adaptive.worlds.validation import ScenarioValidationError

from scenario_files import (
    ONE_BOX, load_problems, simulate_error_lines, write_file as _write)

GOOD = ONE_BOX + """\
  - !Circle {center: [1.0, 3.0], radius: 0.3}
  - !Polygon {vertices: [[4.5, 2.5], [5.5, 2.5], [5.0, 3.5]]}
"""


def _with(**replace):
    """GOOD with top-level lines replaced (key -> new line, None drops)."""
    lines = GOOD.splitlines()
    out, skip = [], False
    for line in lines:
        key = line.split(":")[0] if not line.startswith(" ") else None
        if key is not None:
            skip = False
        if key in replace:
            skip = True
            if replace[key] is not None:
                out.append(replace[key])
            continue
        if not skip:
            out.append(line)
    return "\n".join(out) + "\n"


def _obstacle(text):
    return GOOD + f"  - {text}\n"


# (id, file text, field the first problem names, words in its message)
CASES = [
    ("misspelt-key", _with(starts="strats: [[3.0, 1.0, 1.57]]"), "strats",
     "did you mean 'starts'"),
    ("misspelt-nested-key", GOOD + "planner: {dn: 0.004}\n", "planner.dn",
     "did you mean 'd_n'"),
    ("unknown-key", GOOD + "colour: red\n", "colour", "unknown key"),
    ("goal-wrong-type", _with(goal="goal: here"), "goal",
     "expected a list, got text 'here'"),
    ("number-as-text", GOOD + "planner: {d_n: '0.004'}\n", "planner.d_n",
     "expected a number"),
    ("boolean-as-number", GOOD + "t_max: true\n", "t_max",
     "expected a number, got a boolean"),
    ("list-as-number", GOOD + "t_max: [1, 2, 3]\n", "t_max",
     "expected a number, got a list of 3"),
    ("params-not-mapping", GOOD + "robot: 3\n", "robot",
     "expected a mapping"),
    ("missing-goal", _with(goal=None), "goal", "missing"),
    ("missing-starts", _with(starts=None), "starts", "missing"),
    ("empty-starts", _with(starts="starts: []"), "starts", "empty"),
    ("start-two-numbers", _with(starts="starts: [[3.0, 1.0]]"), "starts[0]",
     "expected [u, v, theta] (3 numbers), got 2"),
    ("goal-three-numbers", _with(goal="goal: [3.0, 5.0, 1.0]"), "goal",
     "expected [u, v] (2 numbers), got 3"),
    ("unknown-obstacle-tag", _obstacle("!Boxx {center: [5, 5], size: [1, 1]}"),
     "obstacles[3]", "unknown obstacle type !Boxx (did you mean !Box?)"),
    ("obstacle-not-mapping", _obstacle("[1, 2, 3]"), "obstacles[3]",
     "expected an obstacle tagged"),
    ("untagged-circle", _obstacle("{center: [5, 5], radius: 0.2}"),
     "obstacles[3]", "without a tag is read as a !Polygon"),
    ("circle-without-radius", _obstacle("!Circle {center: [5, 5]}"),
     "obstacles[3].radius", "missing"),
    ("polygon-two-vertices", _obstacle("!Polygon {vertices: [[0, 5], [1, 5]]}"),
     "obstacles[3].vertices", "at least 3 vertices, got 2"),
    ("polygon-crossing-edges",
     _obstacle("!Polygon {vertices: [[0, 5], [1, 6], [1, 5], [0, 6]]}"),
     "obstacles[3].vertices", "cross: the polygon must be simple"),
    ("polygon-repeated-vertex",
     _obstacle("!Polygon {vertices: [[0, 5], [1, 5], [1, 5], [0, 6]]}"),
     "obstacles[3].vertices", "coincide"),
    ("polygon-vertex-three-numbers",
     _obstacle("!Polygon {vertices: [[0, 5, 1], [1, 5], [0, 6]]}"),
     "obstacles[3].vertices[0]", "expected [u, v] (2 numbers), got 3"),
    ("circle-negative-radius",
     _obstacle("!Circle {center: [5, 5], radius: -0.2}"),
     "obstacles[3].radius", "must be > 0, got -0.2"),
    ("circle-zero-radius", _obstacle("!Circle {center: [5, 5], radius: 0}"),
     "obstacles[3].radius", "must be > 0, got 0"),
    ("box-zero-size", _obstacle("!Box {center: [5, 5], size: [1, 0]}"),
     "obstacles[3].size[1]", "must be > 0, got 0"),
    ("box-negative-size", _obstacle("!Box {center: [5, 5], size: [-1, 1]}"),
     "obstacles[3].size[0]", "must be > 0, got -1"),
    ("nan-goal", _with(goal="goal: [3.0, .nan]"), "goal[1]",
     "must be a finite number, got nan"),
    ("inf-start", _with(starts="starts: [[3.0, 1.0, .inf]]"), "starts[0][2]",
     "must be a finite number, got inf"),
    ("nan-obstacle", _obstacle("!Circle {center: [.nan, 5], radius: 0.2}"),
     "obstacles[3].center[0]", "must be a finite number, got nan"),
    ("nan-parameter", GOOD + "planner: {l: .nan}\n", "planner.l",
     "must be a finite number, got nan"),
    ("inf-parameter", GOOD + "robot: {v_max: .inf}\n", "robot.v_max",
     "must be a finite number, got inf"),
    ("start-inside-obstacle", _with(starts="starts: [[3.0, 3.0, 0.0]]"),
     "starts[0]", "inside an obstacle"),
    ("start-near-obstacle", _with(starts="starts: [[3.0, 2.75, 0.0]]"),
     "starts[0]", "within one robot radius"),
    ("goal-inside-obstacle", _with(goal="goal: [1.0, 3.1]"), "goal",
     "inside an obstacle"),
    ("goal-near-obstacle", _with(goal="goal: [1.0, 3.45]"), "goal",
     "within one robot radius"),
    ("d_n-not-positive", GOOD + "planner: {d_n: 0}\n", "planner.d_n",
     "must be > 0, got 0"),
    ("dt-not-positive", GOOD + "planner: {dt: -0.1}\n", "planner.dt",
     "must be > 0, got -0.1"),
    ("v_max-not-positive", GOOD + "robot: {v_max: 0}\n", "robot.v_max",
     "must be > 0, got 0"),
    ("v_c-not-positive", GOOD + "planner: {v_c: 0}\n", "planner.v_c",
     "must be > 0, got 0"),
    ("d_s-not-below-d_e", GOOD + "planner: {d_s: 0.65}\n", "planner.d_s",
     "must be below the sonar range"),
    ("v_c-above-v_max", GOOD + "planner: {v_c: 0.5}\n", "planner.v_c",
     "exceeds the wheel limit"),
    ("step-faster-than-wheels", GOOD + "planner: {d_n: 0.05}\n",
     "planner.d_n", "faster than the wheel limit"),
    ("body-smaller-than-axle", GOOD + "robot: {body_radius: 0.1}\n",
     "robot.body_radius", "must contain both wheels"),
    ("sonar-count", GOOD + "sonar: {angles_deg: [-10, 10]}\n",
     "sonar.angles_deg", "the paper planner needs the paper's eight"),
    ("sonar-no-angles", GOOD + "planner_kind: extended\n"
     "sonar: {angles_deg: []}\n", "sonar.angles_deg",
     "expected at least one sensor angle"),
    ("sonar-ring-unknown", GOOD + "sonar: {ring: laser360}\n",
     "sonar.ring", "unknown sonar ring 'laser360'; known: paper8, ring16, "
     "laser270"),
    ("sonar-ring-and-its-field", GOOD + "sonar: {ring: ring16, "
     "rays_per_beam: 5}\n", "sonar.ring", "the ring sets rays_per_beam; "
     "give the ring or those fields, not both"),
    ("rays-per-beam-zero", GOOD + "sonar: {rays_per_beam: 0}\n",
     "sonar.rays_per_beam", "must be >= 1, got 0"),
    ("max-turn-out-of-range", GOOD + "planner: {max_turn_deg: 180}\n",
     "planner.max_turn_deg", "must be < 180"),
    ("t_max-not-positive", GOOD + "t_max: 0\n", "t_max", "must be > 0"),
    ("workspace-inverted", GOOD + "workspace: [6, 0, 0, 6]\n", "workspace",
     "expected u_min < u_max"),
    ("noise-probability", GOOD + "noise: {miss_probability: 1.5}\n",
     "noise.miss_probability", "must be <= 1, got 1.5"),
    ("noise-negative-sigma", GOOD + "noise: {range_sigma: -0.01}\n",
     "noise.range_sigma", "must be >= 0"),
]

FILE_CASES = [
    ("not-yaml", "goal: [1, 2\nstarts: [", "", "not valid YAML at line 2"),
    ("empty-file", "", "", "is empty"),
    ("not-a-mapping", "- 1\n- 2\n", "", "expected a mapping of scenario "
     "fields, got a list of 2"),
]


def test_good_file_loads(tmp_path):
    scenario = load_scenario(_write(tmp_path, GOOD))
    assert scenario.name == "bad" and len(scenario.obstacles) == 3


@pytest.mark.parametrize("case_id, text, field, words",
                         CASES + FILE_CASES, ids=[c[0] for c in CASES +
                                                  FILE_CASES])
def test_problem_names_file_field_and_cause(tmp_path, case_id, text, field,
                                            words):
    load_problems(_write(tmp_path, text), field, words)


def test_every_problem_is_reported_at_once(tmp_path):
    text = GOOD + ("planner: {d_n: 0, dt: -1}\n"
                   "robot: {v_max: .nan}\n")
    with pytest.raises(ScenarioValidationError) as info:
        load_scenario(_write(tmp_path, text))
    fields = {p.field for p in info.value.problems}
    assert {"planner.d_n", "planner.dt", "robot.v_max"} <= fields


def test_missing_file_and_folder(tmp_path):
    for path, words in ((tmp_path / "nothere.yaml", "no such file"),
                        (tmp_path, "is a directory")):
        with pytest.raises(ScenarioValidationError, match=words):
            load_scenario(path)


def test_binary_file(tmp_path):
    path = _write(tmp_path, bytes(range(256)) * 4, "binary.yaml")
    with pytest.raises(ScenarioValidationError, match="not a YAML file"):
        load_scenario(path)


@pytest.mark.parametrize("case_id, text, field, words",
                         CASES + FILE_CASES, ids=[c[0] for c in CASES +
                                                  FILE_CASES])
def test_cli_exits_2_with_one_line_per_problem(tmp_path, capsys, case_id,
                                               text, field, words):
    lines = simulate_error_lines(_write(tmp_path, text), capsys)
    assert any(words in line for line in lines)


def test_cli_entry_point_prints_no_traceback(tmp_path):
    """Through the installed script, in a fresh process."""
    path = _write(tmp_path, _with(goal="goal: [3.0, .nan]"))
    script = [sys.executable, "-m", "drake_adaptive.cli", "simulate",
              str(path)]
    done = subprocess.run(script, capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 2
    assert done.stderr.strip() == (
        f"drake-adaptive: error: {path}: goal[1]: must be a finite number, "
        "got nan")


def test_cli_bad_start_index_and_random_arguments(capsys, tmp_path):
    path = _write(tmp_path, GOOD)
    assert main(["simulate", str(path), "--start", "5"]) == 2
    assert main(["random", "--count", "0"]) == 2
    assert main(["random", "--workers", "0"]) == 2
    err = capsys.readouterr().err
    assert "--start 5" in err
    assert "--count: expected a finite number >= 1, got 0" in err
    assert "--workers: expected a finite number >= 1, got 0" in err
    assert "Traceback" not in err


# The options several commands share have one type each (cli/_common.py's
# OPTIONS): every command that takes one refuses a bad value alike.
SHARED_OPTION_CASES = [
    (["simulate", "--t-max", "0"], "--t-max: expected a finite number > 0"),
    (["plot", "x.yaml", "-o", "x.png", "--t-max", "-1"],
     "--t-max: expected a finite number > 0, got -1"),
    (["animate", "x.yaml", "-o", "x.html", "--t-max", "nan"],
     "--t-max: expected a finite number > 0, got nan"),
    (["random", "--t-max", "0"], "--t-max: expected a finite number > 0"),
    (["crossing", "--rotations", "0"],
     "--rotations: expected a finite number >= 1, got 0"),
    (["compare", "--out", "o", "--rotations", "0"],
     "--rotations: expected a finite number >= 1, got 0"),
    (["simulate", "--start", "one"], "--start: invalid int value: 'one'"),
    (["diagram", "-o", "x.svg", "--start", "1.5"],
     "--start: invalid int value: '1.5'"),
]


@pytest.mark.parametrize("args, words", SHARED_OPTION_CASES,
                         ids=[" ".join(a[:1] + a[-2:-1])
                              for a, _ in SHARED_OPTION_CASES])
def test_a_shared_option_is_refused_alike_by_every_command(capsys, args,
                                                           words):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert words in err and "Traceback" not in err


def test_paper_scenarios_are_valid():
    from drake_adaptive.cli import paper_scenario_paths
    import drake_adaptive
    assert paper_scenario_paths() == drake_adaptive.paper_scenario_paths()
    for path in paper_scenario_paths():
        load_scenario(path)


def test_paper_scenarios_come_from_the_package_not_the_working_folder(
        tmp_path, monkeypatch):
    """As after a plain pip install: found inside the installed package,
    whatever the working folder (here an empty one)."""
    import pathlib
    import drake_adaptive
    monkeypatch.chdir(tmp_path)
    paths = drake_adaptive.paper_scenario_paths()
    package = pathlib.Path(drake_adaptive.__file__).parent
    assert [pathlib.Path(p).name for p in paths] == [
        "fig7_four_squares.yaml", "fig8_u_shapes.yaml",
        "fig9_cluttered_maze.yaml", "fig10_mixed_shapes.yaml"]
    assert all(pathlib.Path(p).is_file() and pathlib.Path(p).resolve()
               .is_relative_to(package.resolve()) for p in paths)
    scenarios = drake_adaptive.paper_scenarios()
    assert [s.name for s in scenarios] == [
        "fig7_four_squares", "fig8_u_shapes", "fig9_cluttered_maze",
        "fig10_mixed_shapes"]
    assert sum(len(s.starts) for s in scenarios) == 7


def test_top_level_scenarios_are_the_packaged_files():
    """scenarios/ in the source tree links to the package data (one copy)."""
    import pathlib
    import drake_adaptive
    root = pathlib.Path(__file__).resolve().parent.parent / "scenarios"
    for path in drake_adaptive.paper_scenario_paths():
        path = pathlib.Path(path)
        assert (root / path.name).resolve() == path.resolve()


def test_drake_messages_are_still_bare():
    """Why validation.check_raw exists: what pydrake's yaml_load_typed says
    for each kind of mistake names no field path (see validation's
    docstring). Should Drake improve, this fails: then let Drake report
    that kind and drop the hand-written rule."""
    from pydrake.common.yaml import yaml_load_typed
    from drake_adaptive.worlds.scenario import Scenario

    def drake_says(text):
        try:
            yaml_load_typed(schema=Scenario, data=GOOD + text)
        except Exception as e:  # noqa: BLE001
            return f"{type(e).__name__}: {e}"
        return "accepted"

    assert drake_says("planner: {dn: 0.004}\n") == (
        "RuntimeError: The fields ['dn'] were unknown to the schema")
    assert drake_says("robot: 3\n") == "AssertionError: 3"
    assert drake_says("t_max: [1, 2, 3]\n").startswith(
        "RuntimeError: Expected a <class 'float'> value for 't_max'")
    assert drake_says("sonar: {period: true}\n").startswith(
        "RuntimeError: Expected a <class 'float'> value for 'period'")
    assert drake_says("planner: {d_n: '0.004'}\n") == "accepted"
    assert drake_says("1: one\n").startswith("AttributeError")
    bare = _with(goal="goal: here")
    try:
        yaml_load_typed(schema=Scenario, data=bare)
    except ValueError as e:
        assert "goal" not in str(e)
    else:
        raise AssertionError("Drake now accepts goal: here")


def _changed(obstacle, **fields):
    for name, value in fields.items():
        setattr(obstacle, name, value)
    return obstacle


PYTHON_CASES = {
    # case id of CASES -> the same mistake made on a Scenario in Python.
    "goal-wrong-type": lambda s: setattr(s, "goal", "here"),
    "number-as-text": lambda s: setattr(s.planner, "d_n", "0.004"),
    "boolean-as-number": lambda s: setattr(s, "t_max", True),
    "list-as-number": lambda s: setattr(s, "t_max", [1, 2, 3]),
    "params-not-mapping": lambda s: setattr(s, "robot", 3),
    "start-two-numbers": lambda s: setattr(s, "starts", [[3.0, 1.0]]),
    "goal-three-numbers": lambda s: setattr(s, "goal", [3.0, 5.0, 1.0]),
    "polygon-crossing-edges": lambda s: s.obstacles.append(Polygon(
        vertices=[[0, 5], [1, 6], [1, 5], [0, 6]])),
    # Circle(radius=-0.2) is refused at construction now; a radius made
    # negative afterwards (as a loader fills fields in) meets the rule.
    "circle-negative-radius": lambda s: s.obstacles.append(_changed(
        Circle(center=[5, 5], radius=0.2), radius=-0.2)),
    "box-zero-size": lambda s: s.obstacles.append(Box(
        center=[5, 5], size=[1, 0])),
    "nan-goal": lambda s: setattr(s, "goal", [3.0, math.nan]),
    "start-inside-obstacle": lambda s: setattr(s, "starts",
                                               [[3.0, 3.0, 0.0]]),
    "d_s-not-below-d_e": lambda s: setattr(s.planner, "d_s", 0.65),
    "sonar-count": lambda s: setattr(s.sonar, "angles_deg", [-10, 10]),
    "rays-per-beam-zero": lambda s: setattr(s.sonar, "rays_per_beam", 0),
    "noise-probability": lambda s: setattr(s.noise, "miss_probability",
                                           1.5),
}


@pytest.mark.parametrize("case_id", sorted(PYTHON_CASES))
def test_python_scenario_gets_the_file_rules_and_messages(tmp_path,
                                                          case_id):
    """validate_scenario on a Scenario changed in Python reports what the
    same mistake in a file reports, naming <python> instead of the file."""
    from drake_adaptive.worlds.validation import validate_scenario
    text = next(c[1] for c in CASES if c[0] == case_id)
    with pytest.raises(ScenarioValidationError) as from_file:
        load_scenario(_write(tmp_path, text))
    scenario = load_scenario(_write(tmp_path, GOOD, "good.yaml"))
    PYTHON_CASES[case_id](scenario)
    with pytest.raises(ScenarioValidationError) as from_python:
        validate_scenario(scenario)
    assert [(p.field, p.message) for p in from_python.value.problems] == [
        (p.field, p.message) for p in from_file.value.problems]
    assert all(p.source == "<python>" for p in from_python.value.problems)


def test_python_scenario_of_the_wrong_kind():
    from drake_adaptive.worlds.validation import validate_scenario
    with pytest.raises(ScenarioValidationError, match=(
            "^<python>: expected a Scenario, got dict$")):
        validate_scenario({"goal": [1, 2]})


def test_a_closed_pipe_ends_quietly(tmp_path):
    """`drake-adaptive simulate --json | head -1`: no BrokenPipeError
    traceback once the reader has gone."""
    import subprocess
    import sys
    reader = subprocess.Popen(
        [sys.executable, "-m", "drake_adaptive.cli", "simulate", "--json",
         "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    reader.stdout.readline()
    reader.stdout.close()  # the reader goes away after one line
    _, err = reader.communicate(timeout=300)
    assert b"Traceback" not in err and b"BrokenPipe" not in err, err
    assert reader.returncode == 141
