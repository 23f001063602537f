"""Hostile scenario files and options (issue 9): each is one line
``FILE: FIELD: what is wrong`` and exit status 2, at once and in bounded
memory: never a traceback, a hang or a blow-up."""

import logging
import math
import os
import subprocess
import sys
import time

import pytest

from drake_adaptive.cli import main
from drake_adaptive.worlds import files, validation, yaml_file
from drake_adaptive.geometry.obstacles import Circle, Polygon
from drake_adaptive.worlds.random_worlds import (
    RandomWorldError, WorldOptions, random_world)
from drake_adaptive.worlds.scenario import load_scenario
from drake_adaptive.worlds.validation import (
    ScenarioValidationError, validate_scenario)

from scenario_files import (
    ONE_BOX as GOOD, load_problems, simulate_error_lines,
    write_file as _write)

BIG = "1" + "0" * 400

# (id, file text, field of the first problem, words in its message)
CASES = [
    ("nested-500-lists", GOOD + "t_max: " + "[" * 500 + "]" * 500 + "\n",
     "", "nested deeper than 16 lists or mappings at line 6"),
    ("integer-key", GOOD + "1: one\n", "", "the key 1 is not text"),
    ("null-key", "null: x\n" + GOOD, "", "the key null is not text"),
    ("nested-integer-key", GOOD + "planner: {7: 1.0}\n", "planner",
     "the key 7 is not text"),
    ("list-key", GOOD + "? [1, 2]\n: x\n", "", "is not text"),
    ("huge-rays-per-beam", GOOD + f"sonar: {{rays_per_beam: {BIG}}}\n",
     "sonar.rays_per_beam", "an integer of 401 digits is too large"),
    ("huge-seed", GOOD + f"noise: {{seed: {BIG}}}\n", "noise.seed",
     "too large"),
    ("huge-integer-for-a-float", GOOD + f"t_max: {BIG}\n", "t_max",
     "too large"),
    ("huge-integer-coordinate", GOOD.replace("[3.0, 5.0]", f"[3.0, {BIG}]"),
     "goal[1]", "too large"),
    ("duplicate-top-key", GOOD + "t_max: 5\nt_max: 6\n", "t_max",
     "duplicate key (lines 6 and 7)"),
    ("duplicate-nested-key", GOOD + "planner: {d_n: 0.004, d_n: 0.003}\n",
     "planner.d_n", "duplicate key"),
    ("duplicate-obstacle-key",
     GOOD + "  - !Circle {center: [5, 5], radius: 0.1, radius: 0.2}\n",
     "obstacles[1].radius", "duplicate key"),
    ("start-at-minus-1e308", GOOD.replace("[3.0, 1.0, 1.57]",
                                          "[-1.0e+308, 1.0, 1.57]"),
     "starts[0][0]", "-1e+308 is beyond ±1e+07 m"),
    ("goal-at-1e308", GOOD.replace("[3.0, 5.0]", "[1.0e+308, 5.0]"),
     "goal[0]", "1e+308 is beyond ±1e+07 m"),
    ("vertex-far-away", GOOD + "  - !Polygon {vertices: [[0, 0], [1, 0], "
     "[0, 2.0e+7]]}\n", "obstacles[1].vertices[2][1]", "beyond ±1e+07 m"),
    ("huge-circle", GOOD + "  - !Circle {center: [9, 9], radius: 1.0e+300}\n",
     "obstacles[1].radius", "must be <= 1e+07, got 1e+300"),
    ("too-many-obstacles", GOOD + "  - !Circle {center: [5, 5], radius: "
     "0.1}\n" * validation.MAX_OBSTACLES, "obstacles",
     f"{validation.MAX_OBSTACLES + 1:,} obstacles, more than the "
     f"{validation.MAX_OBSTACLES:,} allowed"),
    ("too-many-vertices", GOOD + "  - !Polygon {vertices: [" + ", ".join(
        f"[{5 + math.cos(a / 1001 * 2 * math.pi):.6f}, "
        f"{9 + math.sin(a / 1001 * 2 * math.pi):.6f}]" for a in range(1001))
     + "]}\n", "obstacles[1].vertices", "1,001 vertices, more than the "
     "1,000 allowed"),
    ("too-many-polygon-pairs", GOOD + "".join(
        "  - !Polygon {vertices: [" + ", ".join(
            f"[{20 + 3 * k + math.cos(a / 1000 * 2 * math.pi):.6f}, "
            f"{9 + math.sin(a / 1000 * 2 * math.pi):.6f}]"
            for a in range(1000)) + "]}\n" for k in range(21)),
     "obstacles", "would test 21,000,000 vertex pairs (the sum of each "
     "polygon's vertex count squared), more than the 20,000,000 allowed"),
    ("too-many-polygon-vertices", GOOD + ("  - !Polygon {vertices: ["
     + ", ".join(f"[{20 + math.cos(a / 10 * 2 * math.pi):.3f}, "
                 f"{20 + math.sin(a / 10 * 2 * math.pi):.3f}]"
                 for a in range(10)) + "]}\n") * 10_001, "obstacles",
     "the polygons have 100,010 vertices in all, more than the 100,000 "
     "allowed"),
    ("alias-bomb", "a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n" + "".join(
        f"{c}: &{c} [*{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, "
        f"*{p}]\n" for p, c in zip("abcdefgh", "bcdefghi")) + GOOD, "",
     "more than 1,000,000 values once aliases are expanded"),
    ("python-tag", GOOD + "t_max: !!python/object/apply:os.system [ls]\n",
     "t_max", "unsupported YAML tag"),
    ("tag-on-a-list", GOOD + "  - !Circle [5, 5]\n", "obstacles[1]",
     "may only mark a mapping"),
]


@pytest.mark.parametrize("case_id, text, field, words", CASES,
                         ids=[c[0] for c in CASES])
def test_hostile_file_is_one_problem_line(tmp_path, case_id, text, field,
                                          words):
    path = _write(tmp_path, text)
    began = time.perf_counter()
    load_problems(path, field, words)
    assert time.perf_counter() - began < 30.0


CLI_CASES = [c for c in CASES if c[0] in {
    "nested-500-lists", "integer-key", "null-key", "huge-rays-per-beam",
    "huge-seed", "duplicate-top-key", "start-at-minus-1e308",
    "goal-at-1e308", "huge-circle", "too-many-obstacles"}]


@pytest.mark.parametrize("case_id, text, field, words", CLI_CASES,
                         ids=[c[0] for c in CLI_CASES])
def test_hostile_file_through_the_cli_exits_2(tmp_path, capsys, case_id,
                                              text, field, words):
    lines = simulate_error_lines(_write(tmp_path, text), capsys)
    assert len(lines) == 1 and words in lines[0]


def test_duplicate_keys_are_all_reported(tmp_path):
    path = _write(tmp_path, GOOD + "t_max: 5\nt_max: 6\nname: a\nname: b\n")
    with pytest.raises(ScenarioValidationError) as info:
        load_scenario(path)
    assert [p.field for p in info.value.problems] == ["t_max", "name"]


def test_a_file_over_the_size_cap_is_refused_unread(tmp_path):
    path = tmp_path / "huge.yaml"
    with open(path, "wb") as f:  # Sparse: 100 MB without writing them.
        f.truncate(100 * 1024 * 1024)
    began = time.perf_counter()
    with pytest.raises(ScenarioValidationError, match=(
            rf"huge.yaml: is 104,857,600 bytes, more than the "
            rf"{yaml_file.MAX_FILE_BYTES:,} a scenario file may have$")):
        load_scenario(path)
    assert time.perf_counter() - began < 1.0


def test_a_file_just_over_the_cap_is_refused(tmp_path):
    path = _write(tmp_path, GOOD + "#" * yaml_file.MAX_FILE_BYTES)
    with pytest.raises(ScenarioValidationError, match="more than the "
                       f"{yaml_file.MAX_FILE_BYTES:,}"):
        load_scenario(path)


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
def test_a_fifo_is_refused_without_blocking(tmp_path):
    """In a child process with a timeout: were the FIFO opened for a
    blocking read, the child would hang (nobody writes to it)."""
    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)
    done = subprocess.run(
        [sys.executable, "-m", "drake_adaptive.cli", "simulate", str(fifo)],
        capture_output=True, text=True, timeout=120)
    assert done.returncode == 2, done.stderr
    assert done.stderr.strip() == (
        f"drake-adaptive: error: {fifo}: is a FIFO (named pipe), not a "
        "regular file; refused unread")


def test_a_device_is_refused(tmp_path):
    with pytest.raises(ScenarioValidationError,
                       match="/dev/zero: is a character device, not a "
                       "regular file"):
        load_scenario("/dev/zero")


def test_a_fifo_swapped_in_after_stat_is_refused(tmp_path, monkeypatch):
    """The check is made on the opened descriptor too (O_NONBLOCK)."""
    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)
    real_stat = os.stat
    regular = real_stat(_write(tmp_path, GOOD, "good.yaml"))
    monkeypatch.setattr(files.os, "stat", lambda p: regular if str(
        p) == str(fifo) else real_stat(p))
    text, problems = yaml_file.read_text(str(fifo))
    assert text is None and "is a FIFO" in str(problems[0])


def test_bounds_allow_the_largest_worlds_in_use(tmp_path):
    """Just inside the bounds is accepted: obstacles 1e6 m apart from a
    file (the broad phase's memory does not grow with extent), and
    MAX_OBSTACLES (20,000) obstacles, 1,000 starts and a 1,000-vertex polygon in Python."""
    text = GOOD + "  - !Circle {center: [-1.0e+6, 1.0e+6], radius: 0.5}\n"
    assert load_scenario(_write(tmp_path, text)).obstacles[1].radius == 0.5
    scenario = load_scenario(_write(tmp_path, GOOD, "good.yaml"))
    scenario.obstacles += [Circle(center=[6 + k % 70 * 0.5, k // 70 * 0.5],
                                  radius=0.1)
                           for k in range(validation.MAX_OBSTACLES - 2)]
    scenario.obstacles.append(Polygon(vertices=[
        [-20 + math.cos(a / 1000 * 2 * math.pi),
         20 + math.sin(a / 1000 * 2 * math.pi)] for a in range(1000)]))
    scenario.starts *= 1000
    validate_scenario(scenario)
    scenario.starts.append(scenario.starts[0])
    with pytest.raises(ScenarioValidationError, match="^<python>: starts: "
                       "1,001 starts, more than the 1,000 allowed$"):
        validate_scenario(scenario)


def test_heading_beyond_two_pi_is_a_warning_once(tmp_path, caplog):
    path = _write(tmp_path, GOOD.replace("1.57]", "90]"))
    with caplog.at_level(logging.WARNING, logger="drake_adaptive.worlds"):
        scenario = load_scenario(path)
        validate_scenario(scenario, str(path))  # Not a second time.
    assert scenario.starts[0][2] == 90.0
    assert [r.getMessage() for r in caplog.records] == [
        f"{path}: starts[0][2]: heading 90 rad is beyond ±2π: headings are "
        "in radians (if degrees were meant, 1.571 rad)"]


def test_heading_within_two_pi_is_not_warned(tmp_path, caplog):
    path = _write(tmp_path, GOOD.replace("1.57]", "-6.2]"))
    with caplog.at_level(logging.WARNING, logger="drake_adaptive.worlds"):
        load_scenario(path)
    assert caplog.records == []


def test_random_world_gives_up_when_nothing_fits():
    options = WorldOptions(size=3.0, min_obstacles=200, max_obstacles=200)
    began = time.perf_counter()
    with pytest.raises(RandomWorldError, match=(
            r"^seed 4: no free start and object found in 50 draws of "
            r"200\.\.\.200 obstacles in a 3 m square")):
        random_world(4, options)
    assert time.perf_counter() - began < 60.0


@pytest.mark.parametrize("options, words", [
    (WorldOptions(min_obstacles=500, max_obstacles=5000),
     "WorldOptions.max_obstacles: must be in 0...1000, got 5000"),
    (WorldOptions(min_obstacles=9, max_obstacles=3),
     "WorldOptions.min_obstacles: 9 is more than max_obstacles = 3"),
    (WorldOptions(size=1e8), "WorldOptions.size: must be in [2, 1e+07] m"),
    (WorldOptions(size=math.nan), "WorldOptions.size: must be a finite"),
    (WorldOptions(min_separation=99.0), "WorldOptions.min_separation"),
])
def test_random_world_options_are_checked(options, words):
    with pytest.raises(RandomWorldError) as info:
        random_world(0, options)
    assert words in str(info.value) and "\n" not in str(info.value)


def test_cli_max_obstacles_beyond_the_bound(capsys):
    assert main(["random", "--max-obstacles", "10000", "-n", "1"]) == 2
    err = capsys.readouterr().err
    assert err == ("drake-adaptive: error: --max-obstacles: must be in "
                   "0...1000, got 10000\n")


@pytest.mark.parametrize("loader", ["libyaml", "pure-python"])
def test_events_pass_keeps_the_composer_from_recursing(monkeypatch,
                                                       loader):
    """The depth cap is checked before PyYAML composes (recursively), with
    libyaml's loader or without it (libyaml alone stops at 1,000 levels)."""
    import yaml
    if loader == "pure-python":
        monkeypatch.setattr(yaml_file, "_LOADER", yaml.SafeLoader)
    for depth in (17, 500, 5000):
        data, problems = yaml_file.parse(
            "a: " + "[" * depth + "]" * depth, "x")
        assert data is None and len(problems) == 1
        assert ("nested deeper than 16" in str(problems[0])
                or "exceeded maximum nesting depth" in str(problems[0]))
    data, problems = yaml_file.parse("a: " + "[" * 15 + "]" * 15, "x")
    assert problems == [] and data == {"a": [[[[[[[[[[[[[[[]]]]]]]]]]]]]]]}


def test_in_memory_huge_numbers_are_problems_not_overflows(tmp_path):
    scenario = load_scenario(_write(tmp_path, GOOD))
    scenario.sonar.rays_per_beam = 10 ** 400
    scenario.obstacles.append(Circle(center=[5.0, 5.0], radius=10 ** 400))
    with pytest.raises(ScenarioValidationError) as info:
        validate_scenario(scenario)
    assert [str(p) for p in info.value.problems] == [
        "<python>: obstacles[1].radius: an integer of 401 digits is too "
        "large (at most ±2^63)",
        "<python>: sonar.rays_per_beam: an integer of 401 digits is too "
        "large (at most ±2^63)"]


def test_bounded_random_worlds_are_the_worlds_of_before():
    """Bounding the draws changed no world: the digest of the worlds
    (goal, starts, obstacles, t_max, workspace) of seeds 0-199 and of 20
    crowded ones is the one computed with the unbounded loop of commit
    896a2c1, so the docs' 1,000-world tables still hold."""
    import hashlib
    digest = hashlib.sha256()

    def world(s):
        return repr((s.goal, s.starts, [(type(o).__name__, vars(o))
                                        for o in s.obstacles], s.t_max,
                     s.workspace)).encode()

    for seed in range(200):
        digest.update(world(random_world(seed)))
    for seed in range(20):
        digest.update(world(random_world(seed, WorldOptions(
            max_obstacles=30, size=8.0))))
    assert digest.hexdigest() == (
        "c6a2536cba5c52f8f52acffeb278cb1c28f8883c727feddb67618b040558c64f")
