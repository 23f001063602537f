"""Bad scenario files: each problem is one line naming the file, the field
and what is wrong; the API raises ScenarioValidationError, the CLI exits 2
without a traceback. docs/robustness.md lists these cases by their ids."""

import subprocess
import sys

import pytest

from drake_adaptive.cli import main
from drake_adaptive.worlds.scenario import ScenarioError, load_scenario
from drake_adaptive.worlds.validation import ScenarioValidationError

GOOD = """\
goal: [3.0, 5.0]
starts:
  - [3.0, 1.0, 1.57]
obstacles:
  - !Box {center: [3.0, 3.0], size: [1.0, 0.2]}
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
     "sonar.angles_deg", "expected the 8 sonar angles"),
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


def _write(tmp_path, text, name="bad.yaml"):
    path = tmp_path / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    return path


def test_good_file_loads(tmp_path):
    scenario = load_scenario(_write(tmp_path, GOOD))
    assert scenario.name == "bad" and len(scenario.obstacles) == 3


@pytest.mark.parametrize("case_id, text, field, words",
                         CASES + FILE_CASES, ids=[c[0] for c in CASES +
                                                  FILE_CASES])
def test_problem_names_file_field_and_cause(tmp_path, case_id, text, field,
                                            words):
    path = _write(tmp_path, text)
    with pytest.raises(ScenarioValidationError) as info:
        load_scenario(path)
    problems = info.value.problems
    assert isinstance(info.value, ScenarioError)
    matching = [p for p in problems if p.field == field and words in
                p.message]
    assert matching, [str(p) for p in problems]
    assert all(str(p).startswith(f"{path}: ") for p in problems)
    assert all("\n" not in str(p) for p in problems)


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
    path = _write(tmp_path, text)
    assert main(["simulate", str(path), "--quiet"]) == 2
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert lines and all(line.startswith(f"drake-adaptive: error: {path}: ")
                         for line in lines)
    assert any(words in line for line in lines)
    assert "Traceback" not in captured.err and captured.out == ""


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


def test_paper_scenarios_are_valid():
    from drake_adaptive.cli import paper_scenario_paths
    for path in paper_scenario_paths():
        load_scenario(path)
