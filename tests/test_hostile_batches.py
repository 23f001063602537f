"""Hostile input to the batch commands (issue 18): barn, crossing, compare,
sweep, random and animate. Each case runs the command in a child process
under a 1 GB address-space limit and a 30 s timeout, and must give one
line on stderr (argparse: its usage line and the error line), exit status
2, no traceback, and leave every file it was given as it was."""

import http.server
import json
import os
import resource
import shutil
import signal
import subprocess
import threading
import time

import numpy as np
import pytest

from cli_child import CLI, cli_child, next_lines

# Batches in child processes, signalled and resource-limited.
pytestmark = pytest.mark.slow

DATA = os.path.join(os.path.dirname(__file__), "data", "barn")
MEMORY = 1 << 30
TIMEOUT = 30.0


def _limits():
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY, MEMORY))


def _run(args, *, cwd=None, timeout=TIMEOUT, stdout=subprocess.PIPE):
    began = time.monotonic()
    proc = subprocess.run(CLI + [str(a) for a in args], cwd=cwd,
                          stdout=stdout, stderr=subprocess.PIPE, text=True,
                          preexec_fn=_limits, timeout=timeout)
    return proc, time.monotonic() - began


def _one_line(args, words, **kwargs):
    """Runs ``args``; asserts exit 2 and one error line holding ``words``
    (after at most argparse's one usage line). Returns the process."""
    proc, took = _run(args, **kwargs)
    err = proc.stderr.splitlines()
    out = proc.stdout or ""
    assert "Traceback" not in proc.stderr + out, proc.stderr[-2000:]
    assert proc.returncode == 2, (proc.returncode, proc.stderr[-2000:])
    errors = [line for line in err if not line.startswith("usage:")]
    assert len(errors) == 1 and len(err) <= 2, err[:5]
    assert words in errors[0], errors[0]
    assert took < TIMEOUT
    return proc


def _snapshot(folder):
    """Every file under ``folder`` with its bytes (links as their target)."""
    found = {}
    for root, _, names in os.walk(folder):
        for name in names:
            path = os.path.join(root, name)
            found[path] = (os.readlink(path) if os.path.islink(path)
                           else open(path, "rb").read())
    return found


def _barn_copy(tmp_path, indices=(0, 2, 4), name="barn"):
    """A BARN folder with the vendored worlds (0, 2, 4) under ``indices``
    (cycling through the three)."""
    folder = tmp_path / name
    (folder / "path_files").mkdir(parents=True)
    for n, k in enumerate(indices):
        source = (0, 2, 4)[n % 3]
        shutil.copy(os.path.join(DATA, f"world_{source}.world"),
                    folder / f"world_{k}.world")
        shutil.copy(os.path.join(DATA, "path_files", f"path_{source}.npy"),
                    folder / "path_files" / f"path_{k}.npy")
    return folder


# --- 1. Counts and ranges: refused before anything is allocated ----------

@pytest.mark.parametrize("args, words", [
    (["barn", DATA, "--worlds", "0:1000000000000"],
     "1,000,000,000,000 indices, more than the 100,000"),
    (["barn", DATA, "--worlds", "0:30000000"], "30,000,000 indices"),
    (["crossing", "--robots", "0:1000000000"], "at least one robot"),
    (["crossing", "--robots", "2:1000000000"], "at most 24 robots"),
    (["crossing", "--robots", "1000"], "at most 24 robots"),
    (["crossing", "--rotations", "1000000000"], "--rotations 1000000000"),
    (["compare", "--out", "{tmp}/c", "--suites", "random", "--random",
      "1000000000000"], "at most 100,000 worlds"),
], ids=["barn-1e12", "barn-3e7", "crossing-1e9", "crossing-2..1e9",
        "crossing-1000", "rotations-1e9", "compare-random-1e12"])
def test_counts_are_bounded_before_allocation(tmp_path, args, words):
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    _one_line(args, words)


def _spec(tmp_path, text, name="spec.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return path


RANDOM_WORLD = "worlds:\n  random: {seeds: [1]}\n"


@pytest.mark.parametrize("text, words", [
    ("worlds:\n  random: {seeds: {first: 0, count: 10000000}}\n"
     "grid: {planner.d_s: [" + ", ".join(
         f"{0.1 + k * 1e-4:.4f}" for k in range(100)) + "]}\n",
     "worlds.random.seeds"),
    (RANDOM_WORLD + "seeds: [" + ", ".join(map(str, range(2000)))
     + "]\ngrid: {planner.d_s: [" + ", ".join(
         f"{0.1 + k * 1e-4:.4f}" for k in range(600)) + "]}\n",
     "1,200,000 runs; at most 1,000,000"),
    (RANDOM_WORLD + "grid: {planner.d_s: [" + ", ".join(
        f"{0.1 + k * 1e-5:.5f}" for k in range(1001)) + "]}\n",
     "1,001 values, more than the 1,000"),
    # 367 bytes of aliases that expand to 10^8 values.
    ("a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n" + "".join(
        f"{c}: &{c} [*{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, "
        f"*{p}]\n" for p, c in zip("abcdefg", "bcdefgh"))
     + RANDOM_WORLD + "seeds: *h\n", "aliases are expanded"),
    (RANDOM_WORLD + "seeds: " + "[" * 500 + "]" * 500 + "\n",
     "nested deeper than 16"),
    (RANDOM_WORLD + "grid: {planner.d_s: [2026-12-18]}\n", "a date value"),
    (RANDOM_WORLD + "grid: {planner.d_s: [!!binary aGk=]}\n",
     "a bytes value"),
    (RANDOM_WORLD + "grid:\n  ? [1, 2]\n  : [1]\n", "is not text"),
    (RANDOM_WORLD + "set: {1: 2}\n", "the key 1 is not text"),
    ("worlds:\n  random: {seeds: {first: true, count: 2}}\n",
     "worlds.random.seeds"),
    (RANDOM_WORLD + "seeds: [3, 3]\n", "seeds[1]: 3 is given twice"),
    (RANDOM_WORLD + "planners: [paper, paper]\n",
     "planners[1]: 'paper' is given twice"),
    ("worlds:\n  random: {seeds: [1, 1]}\n",
     "worlds.random.seeds: a value is given twice"),
    ("worlds:\n  files: [{root}/scenarios/fig7_four_squares.yaml, "
     "{root}/scenarios/fig7_four_squares.yaml]\n",
     "worlds.files[1]: "),
    ("worlds:\n  files: [{root}/scenarios/fig7_four_squares.yaml, "
     "{root}/scenarios/fig7_*.yaml]\n", "is given twice (also by "
     "worlds.files[0])"),
], ids=["seeds-1e7", "product-1.2e6", "grid-1001", "alias-chain",
        "nesting-500", "date", "bytes", "list-key", "integer-set-key",
        "first-true", "seeds-twice", "planners-twice", "random-seeds-twice",
        "file-twice", "file-twice-by-glob"])
def test_hostile_sweep_specs(tmp_path, text, words):
    root = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
    spec = _spec(tmp_path, text.replace("{root}", root))
    proc = _one_line(["sweep", spec, "--out", tmp_path / "o"], words)
    assert len(proc.stderr) < 2000


def test_bad_input_inside_a_sweep_is_rows_and_exit_2(tmp_path):
    from drake_adaptive.engine.sweep import read_table
    folder = _barn_copy(tmp_path, indices=(0, 1))
    (folder / "world_1.world").write_text("<sdf><world>")  # not XML
    spec = _spec(tmp_path, f"worlds:\n  barn: {{folder: {folder}, "
                 "indices: [0, 1]}\nset: {t_max: 5.0}\n")
    out = tmp_path / "out"
    proc, _ = _run(["sweep", spec, "--out", out, "--workers", "1",
                    "--quiet"], timeout=60)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.splitlines() == [proc.stderr.strip()]
    assert "bad input in 1 worlds: barn_1" in proc.stderr
    assert "not well-formed XML" in proc.stderr
    rows = read_table(out / "runs.csv")
    assert sorted(r.world for r in rows) == ["barn_0", "barn_1"]


def test_ticks_and_frames_are_bounded(tmp_path):
    scenario = tmp_path / "s.yaml"
    scenario.write_text("goal: [3.0, 5.0]\nstarts: [[3.0, 1.0, 1.57]]\n"
                        "planner: {dt: 1.0e-9}\n")
    # The plant's and sonar's periods follow planner.dt (the one-rate
    # rule), so the one line is the tick bound's.
    proc, _ = _run(["simulate", scenario, "--quiet"])
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "ticks, more than the 1,000,000" in proc.stderr
    good = tmp_path / "g.yaml"
    good.write_text("goal: [3.0, 5.0]\nstarts: [[3.0, 1.0, 1.57]]\n")
    _one_line(["simulate", good, "--quiet", "--t-max", "1e9"],
              "ticks, more than the 1,000,000")
    _one_line(["animate", good, "-o", tmp_path / "a.html", "--speed",
               "1e-300"], "more than the 100,000 a replay may have")
    assert not (tmp_path / "a.html").exists()


def test_simulate_robots_bounds_its_ticks_as_simulate_does():
    from pydrake.systems.framework import DiagramBuilder
    from drake_adaptive.loop.robots import add_adaptive_robot
    from drake_adaptive.loop.simulate import simulate_robots
    builder = DiagramBuilder()
    robot = add_adaptive_robot(builder, name="r", start=[0.0, 0.0, 0.0],
                               goal=[1.0, 0.0], log=True)
    with pytest.raises(ValueError, match="ticks, more than the 1,000,000"):
        simulate_robots(builder.Build(), [robot], t_max=1e12)


def test_a_scenario_the_multibody_robot_cannot_run_is_one_line(tmp_path):
    """Wheels other than the shipped model's: bad input, not a traceback."""
    scenario = tmp_path / "s.yaml"
    scenario.write_text("goal: [3.0, 5.0]\nstarts: [[3.0, 1.0, 1.57]]\n"
                        "robot: {half_axle: 0.19}\n")
    _one_line(["simulate", scenario, "--robot", "multibody", "--quiet",
               "--t-max", "1"], "the model's is 0.167 m")


# --- 2. Files a batch reads: caps, non-regular files, shapes -------------

def test_a_huge_world_file_is_bad_input_and_the_others_run(tmp_path):
    folder = _barn_copy(tmp_path, indices=(0, 1))
    with open(folder / "world_1.world", "r+b") as f:
        f.truncate(100 * 1024 * 1024)  # sparse: 100 MB, none written
    proc, took = _run(["barn", folder, "--worlds", "0,1", "--workers", "1",
                       "--json", "--quiet", "--set", "t_max=5"])
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.splitlines() == [proc.stderr.strip()]
    assert "bad input in 1 of 2 worlds: barn_1" in proc.stderr
    assert "more than the 8,388,608 a world file may have" in proc.stderr
    rows = [json.loads(x) for x in proc.stdout.splitlines()[:-1]]
    assert {r["world"]: r["outcome"] != "error" for r in rows} == {
        "barn_0": True, "barn_1": False}


def _npy_claiming(shape) -> bytes:
    """A small ``.npy`` whose header claims an array of ``shape``."""
    import io
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(header, {
        "descr": "<f8", "fortran_order": False, "shape": shape})
    return header.getvalue() + bytes(16)


@pytest.mark.parametrize("damage, words", [
    (lambda p: np.save(p, np.full((5, 2), np.nan)), "NaN or inf"),
    (lambda p: np.save(p, np.array([[1, 2]], dtype=object),
                       allow_pickle=True), "cannot read the reference"),
    (lambda p: open(p, "wb").write(b"\x93NUMPY garbage"), "cannot read"),
    (lambda p: np.save(p, np.ones((3, 3))), "an (n, 2) array"),
    (lambda p: (os.unlink(p), os.mkfifo(p)), "a FIFO"),
    (lambda p: np.save(p, np.array([[-2 ** 63, 3], [1, 2]], np.int64)),
     "a grid cell beyond ±1000"),
    (lambda p: open(p, "wb").write(_npy_claiming((4_000_000_000, 2))),
     "its header claims shape (4000000000, 2) of float64"),
], ids=["nan", "pickled", "garbage", "shape", "fifo", "int64-min",
        "header-claims-60-GiB"])
def test_a_bad_reference_path_is_bad_input(tmp_path, damage, words):
    folder = _barn_copy(tmp_path, indices=(0,))
    damage(str(folder / "path_files" / "path_0.npy"))
    proc, _ = _run(["barn", folder, "--worlds", "0", "--workers", "1",
                    "--quiet", "--set", "t_max=5"])
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.splitlines() == [proc.stderr.strip()]
    assert "bad input in 1 of 1 worlds: barn_0" in proc.stderr
    assert words in proc.stderr


def _compare_random(tmp_path, *extra, out="o"):
    return ["compare", "--out", tmp_path / out, "--suites", "random",
            "--random", "1", "--planners", "paper", "--workers", "1",
            "--quiet", *extra]


def _comparison(tmp_path, rows, name="old.json", **extra):
    path = tmp_path / name
    path.write_text(json.dumps({"note": "n", "rows": rows} | extra))
    return path


ROW = {"suite": "random", "world": "seed_0", "planner": "paper",
       "outcome": "reached", "reason": "", "sim_time": 10.0,
       "path_length": 1.0, "reference_length": 1.0,
       "shortest_length": 1.0, "min_clearance": 0.1, "reachable": True,
       "reachability_certain": True, "wall_time": 1.0}


@pytest.mark.parametrize("make, words", [
    (lambda t: "/dev/zero", "a character device"),
    (lambda t: (os.mkfifo(t / "fifo"), t / "fifo")[1], "a FIFO"),
    (lambda t: t, "is a directory"),
    (lambda t: _comparison(t, {"a": 1}), "rows: expected a list"),
    (lambda t: _comparison(t, [ROW | {"outcome": ["reached"]}]),
     "rows[0]: outcome: expected text"),
    (lambda t: _comparison(t, [ROW | {"sim_time": "ten"}]),
     "rows[0]: sim_time: expected a finite number"),
    (lambda t: _comparison(t, [ROW | {"suite": {"x": 1}}]),
     "rows[0]: suite: expected text"),
    (lambda t: (t / "big.json").write_text(
        '{"rows": [{"path_length": 1' + "0" * 400 + "}]}") and t / "big.json",
     "an integer of 401 digits (at most 19)"),
    (lambda t: (t / "inf.json").write_text(
        '{"rows": [{"path_length": 1e400}]}') and t / "inf.json", "rows[0]"),
    (lambda t: (t / "deep.json").write_text(
        "[" * 100_000 + "]" * 100_000) and t / "deep.json",
     "nested deeper than 32"),
    (lambda t: _comparison(t, [ROW | {"sim_time": 1.7e308}] * 2),
     "rows[0]: sim_time: 1.7e+308 is beyond ±1e+09"),
], ids=["dev-zero", "fifo", "directory", "rows-not-a-list", "outcome-list",
        "sim-time-text", "unhashable-suite", "1e400-digits", "1e400",
        "deep-nesting", "huge-sums"])
def test_hostile_reuse_files(tmp_path, make, words):
    path = make(tmp_path)
    _one_line(_compare_random(tmp_path, "--reuse", path), words)
    assert not (tmp_path / "o" / "comparison.md").exists()


@pytest.mark.parametrize("runs, words", [
    ([{"world": "barn0"}], "runs[0]: suite: expected text"),
    ([ROW | {"suite": "barn", "world": "barn"}], "is not barn_K"),
    ([ROW | {"suite": "barn", "world": 12}], "world: expected text"),
    ([ROW | {"suite": "barn", "world": "barn_0", "sim_time": "slow"}],
     "sim_time: expected a finite number"),
    ("nope", "runs: expected a list"),
], ids=["no-underscore", "no-index", "numeric-name", "text-time",
        "runs-not-list"])
def test_hostile_barn_results(tmp_path, runs, words):
    path = tmp_path / "barn_paper.json"
    path.write_text(json.dumps({"runs": runs, "set": []}))
    _one_line(["compare", "--out", tmp_path / "o", "--suites", "barn",
               "--barn", DATA, "--barn-worlds", "0", "--planners", "paper",
               "--barn-results", path, "--quiet"], words)


# --- 3. Nothing replaced without --force; no writing through links -------

def test_barn_out_does_not_replace_a_finished_batch(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "barn_paper.json").write_text("mine")
    before = _snapshot(out)
    _one_line(["barn", DATA, "--worlds", "0", "--out", out, "--quiet"],
              "barn_paper.json exists (a finished batch); add --force")
    assert _snapshot(out) == before


def test_compare_needs_out_and_does_not_replace(tmp_path):
    # No default folder: run from anywhere, it writes nowhere unasked.
    proc = _one_line(["compare", "--suites", "random", "--random", "1"],
                     "the following arguments are required: --out",
                     cwd=tmp_path)
    assert os.listdir(tmp_path) == []
    assert proc.stderr.startswith("usage:")
    out = tmp_path / "out"
    out.mkdir()
    (out / "comparison.md").write_text("mine")
    before = _snapshot(out)
    _one_line(_compare_random(tmp_path, out="out"),
              "comparison.md exists; add --force")
    assert _snapshot(out) == before


def test_sweep_does_not_replace_a_users_figure_or_write_through_links(
        tmp_path):
    spec = _spec(tmp_path, RANDOM_WORLD + "set: {t_max: 5.0}\n")
    out = tmp_path / "out"
    out.mkdir()
    (out / "summary.png").write_text("my figure")
    before = _snapshot(out)
    _one_line(["sweep", spec, "--out", out, "--quiet"],
              "holds summary.png but no runs.csv")
    assert _snapshot(out) == before
    os.unlink(out / "summary.png")
    target = tmp_path / "elsewhere.csv"
    target.write_text("precious\n")
    os.symlink(target, out / "runs.csv")
    _one_line(["sweep", spec, "--out", out, "--quiet"],
              "is a symbolic link")
    assert target.read_text() == "precious\n"
    os.unlink(out / "runs.csv")
    os.symlink(target, out / "summary.png")
    _one_line(["sweep", spec, "--out", out, "--quiet"],
              "is a symbolic link")
    assert target.read_text() == "precious\n"


# --- 4. One writer per table; damaged rows named, never run twice --------

SLOW_SPEC = """\
worlds:
  random: {seeds: {first: 10000, count: 6}, size: 4.0, max_obstacles: 5}
set: {t_max: 100.0}
"""


def test_two_sweeps_on_one_out_never_duplicate_a_row(tmp_path):
    from drake_adaptive.engine.sweep import read_table
    spec = _spec(tmp_path, SLOW_SPEC)
    out = tmp_path / "out"
    with cli_child(["sweep", spec, "--out", out, "--workers", "1",
                    "--verbose"], preexec_fn=_limits) as first:
        # The first holds the lock once it reports its first run; stopped
        # there (SIGSTOP), it is surely still running when the second
        # starts.
        next_lines(first, 1, "  random_")
        first.send_signal(signal.SIGSTOP)
        try:
            _one_line(["sweep", spec, "--out", out, "--workers", "1"],
                      "another batch is writing this table")
        finally:
            first.send_signal(signal.SIGCONT)
        first.communicate(timeout=120)
    rows = read_table(out / "runs.csv")
    ids = [r.run_id for r in rows]
    assert len(ids) == 6 and len(set(ids)) == 6


def _finished_table(tmp_path):
    spec = _spec(tmp_path, "worlds:\n  random: {seeds: [10001, 10003, "
                 "10004], size: 4.0, max_obstacles: 5}\nset: {t_max: 5.0}\n")
    out = tmp_path / "out"
    proc, _ = _run(["sweep", spec, "--out", out, "--workers", "1",
                    "--quiet"], timeout=120)
    assert proc.returncode in (0, 1), proc.stderr
    return spec, out


def test_damaged_sweep_rows_are_named_by_line_and_kept(tmp_path):
    spec, out = _finished_table(tmp_path)
    table = out / "runs.csv"
    lines = table.read_text().splitlines(keepends=True)
    assert len(lines) == 4
    for damaged, words in (
            (lines[:2] + ["abc,def\n"] + lines[2:], "line 3: 2 fields"),
            (lines + [lines[2]], "line 5: run "),
            ):
        table.write_text("".join(damaged))
        before = table.read_bytes()
        _one_line(["sweep", spec, "--out", out, "--quiet"], words)
        assert table.read_bytes() == before
    table.write_bytes("".join(lines[:2]).encode() + b"\xff\xfe,x\n"
                      + "".join(lines[2:]).encode())
    before = table.read_bytes()
    _one_line(["sweep", spec, "--out", out, "--quiet"],
              "line 3: not UTF-8 text")
    assert table.read_bytes() == before
    os.unlink(table)
    os.mkdir(table)
    _one_line(["sweep", spec, "--out", out, "--quiet"], "is a directory")


def test_a_cut_short_last_row_is_repaired_and_said(tmp_path):
    from drake_adaptive.engine.sweep import read_table
    spec, out = _finished_table(tmp_path)
    table = out / "runs.csv"
    text = table.read_text()
    table.write_text(text[:-20])  # the last row cut mid-line
    proc, _ = _run(["sweep", spec, "--out", out, "--workers", "1"],
                   timeout=120)
    assert proc.returncode in (0, 1) and "Traceback" not in proc.stderr
    assert "its last line was cut short" in proc.stderr
    rows = read_table(table)
    assert len(rows) == 3 and len({r.run_id for r in rows}) == 3


def test_an_edited_scenario_file_does_not_keep_its_rows(tmp_path):
    from drake_adaptive.engine.sweep import load_spec
    world = tmp_path / "w.yaml"
    world.write_text("goal: [3.0, 5.0]\nstarts: [[3.0, 1.0, 1.57]]\n")
    spec = _spec(tmp_path, "worlds: {files: [w.yaml]}\n")
    first = [t.run_id for t in load_spec(spec).tasks()]
    assert first == [t.run_id for t in load_spec(spec).tasks()]
    world.write_text("goal: [3.0, 4.0]\nstarts: [[3.0, 1.0, 1.57]]\n")
    assert [t.run_id for t in load_spec(spec).tasks()] != first


def test_an_edited_barn_world_does_not_keep_its_sweep_rows(tmp_path):
    from drake_adaptive.engine.sweep import load_spec
    folder = _barn_copy(tmp_path, indices=(0, 1))
    spec = _spec(tmp_path, f"worlds:\n  barn: {{folder: {folder}, "
                 "indices: [0, 1]}\n")
    first = [t.run_id for t in load_spec(spec).tasks()]
    assert first == [t.run_id for t in load_spec(spec).tasks()]
    shutil.copy(os.path.join(DATA, "world_4.world"), folder / "world_1.world")
    again = [t.run_id for t in load_spec(spec).tasks()]
    assert again[0] == first[0] and again[1] != first[1]


def test_interrupted_barn_out_keeps_finished_worlds_and_resumes(tmp_path):
    folder = _barn_copy(tmp_path, indices=range(6))
    out = tmp_path / "out"
    args = ["barn", folder, "--worlds", "0:6", "--workers", "1",
            "--set", "t_max=5", "--out", out, "--verbose"]
    with cli_child(args, preexec_fn=_limits) as proc:
        next_lines(proc, 2, "  barn_")  # two worlds finished, a line each
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "Traceback" not in err
    rows_file = out / "barn_paper.rows.jsonl"
    kept = rows_file.read_text().splitlines()[1:]
    finished = {json.loads(x)["row"]["world"] for x in kept}
    assert 2 <= len(finished) < 6
    assert not (out / "barn_paper.json").exists()
    assert (out / "reachability.json").exists()

    again, _ = _run(args, timeout=120)
    assert again.returncode in (0, 1), again.stderr
    ran = {line.split(":")[0].strip() for line in again.stderr.splitlines()
           if line.startswith("  barn_")}
    # Only the rest ran; every world is in the rows, once.
    assert ran == {f"barn_{k}" for k in range(6)} - finished
    worlds = [json.loads(x)["row"]["world"]
              for x in rows_file.read_text().splitlines()[1:]]
    assert sorted(worlds) == sorted(f"barn_{k}" for k in range(6))
    assert f"{len(finished)} of these from an earlier session" in again.stdout
    saved = json.loads((out / "barn_paper.json").read_text())
    assert len(saved["runs"]) == 6
    # Its reachability kept for the next batch: one entry per world file
    # (three distinct files here) for this body.
    cache = json.loads((out / "reachability.json").read_text())["entries"]
    assert len(cache) == 3


def test_damaged_barn_rows_are_named_by_line(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    header = json.dumps({"format": "drake-adaptive barn rows 1",
                         "planner": "paper", "set": [], "body_radius": None})
    rows = out / "barn_paper.rows.jsonl"
    for body, words in (
            (header + "\n{not json\n", "line 2: not JSON"),
            (header + "\n" + json.dumps({"row": ROW | {"outcome": [1]},
                                         "path": [], "world_hash": ""})
             + "\n", "line 2: outcome: expected text"),
            ('{"format": "other"}\n', "written by a barn run of other "
             "settings")):
        rows.write_text(body)
        _one_line(["barn", DATA, "--worlds", "0", "--out", out, "--quiet"],
                  words)
        assert rows.read_text() == body


# --- 5. --scheduler ------------------------------------------------------

@pytest.fixture
def http_server():
    """A plain HTTP server on loopback that stops itself after 60 s."""
    server = http.server.HTTPServer(("127.0.0.1", 0),
                                    http.server.BaseHTTPRequestHandler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    timer = threading.Timer(60.0, server.shutdown)
    timer.start()
    yield f"tcp://127.0.0.1:{server.server_address[1]}"
    timer.cancel()
    server.shutdown()
    server.server_close()


@pytest.mark.parametrize("address, words", [
    ("garbage", "expected tcp://HOST:PORT"),
    ("", "expected tcp://HOST:PORT"),
    ("inproc://x", "expected tcp://HOST:PORT"),
    ("tcp://127.0.0.1:1", "cannot connect within 5 s"),
    ("tcp://127.0.0.1:99999", "port 99999 is not in 1..65535"),
])
def test_bad_scheduler_addresses_are_one_line(address, words):
    began = time.monotonic()
    _one_line(["random", "-n", "2", "--scheduler", address, "--quiet"],
              words)
    assert time.monotonic() - began < 15.0


def test_a_peer_that_is_not_dask_is_recognised(http_server):
    began = time.monotonic()
    _one_line(["random", "-n", "2", "--scheduler", http_server, "--quiet"],
              "not a Dask scheduler (heard nothing within 5 s)")
    assert time.monotonic() - began < 15.0


def test_docs_say_the_scheduler_has_no_authentication():
    text = open(os.path.join(os.path.dirname(__file__), "..", "docs",
                             "batches.md")).read()
    assert "no authentication" in text


# --- 6. Noise and output errors ------------------------------------------

def test_a_local_cluster_prints_no_dashboard_warning(tmp_path):
    import socket
    # Dask's default HTTP port held (as another cluster on the machine
    # would): a cluster that still asked for it would warn "Port 8787 is
    # already in use".
    holder = socket.socket()
    try:
        holder.bind(("127.0.0.1", 8787))
        holder.listen(1)
    except OSError:
        pass  # held by someone already: the same condition
    try:
        proc, _ = _run(["random", "-n", "2", "--workers", "2", "--size",
                        "4", "--max-obstacles", "2", "--t-max", "5",
                        "--quiet"], timeout=120)
    finally:
        holder.close()
    assert proc.returncode in (0, 1), proc.stderr
    assert "8787" not in proc.stderr and "dashboard" not in proc.stderr


def test_stdout_on_a_full_disk_is_one_line():
    with open("/dev/full", "w") as full:
        proc, _ = _run(["planners"], stdout=full)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.splitlines() == [
        "drake-adaptive: error: output: No space left on device"]


# --- 7. The Python API names the wrong argument --------------------------

def test_add_adaptive_robot_names_the_wrong_argument():
    from pydrake.systems.framework import DiagramBuilder
    from drake_adaptive.loop.robots import add_adaptive_robot
    from drake_adaptive.params import PlannerParams
    start = [0.0, 0.0, 0.0]
    cases = [
        (dict(builder="a builder"), "builder must be a pydrake"),
        (dict(obstacles=[1.0]), "obstacles[0] must be a Circle"),
        (dict(obstacles="walls"), "obstacles must be a sequence"),
        (dict(planner={"dt": 0.1}), "planner must be a PlannerParams"),
        (dict(robot=PlannerParams()), "robot must be a RobotParams"),
        (dict(scene_graph="sg"), "scene_graph must be a pydrake SceneGraph"),
        (dict(sonar=3), "sonar must be a SonarParams"),
        (dict(controller=[]), "controller must be a ControllerParams"),
        (dict(noise=0.1), "noise must be a NoiseParams"),
        (dict(plant="x"), "plant must be a pydrake MultibodyPlant"),
        (dict(drive={"damping": 5}), "drive must be a WheelDriveParams"),
    ]
    for kwargs, words in cases:
        builder = kwargs.pop("builder", DiagramBuilder())
        with pytest.raises(TypeError) as info:
            add_adaptive_robot(builder, name="r", start=start, **kwargs)
        assert words in str(info.value), (kwargs, str(info.value))


def test_a_generator_of_obstacles_reaches_the_sonar_whole():
    """The argument check reads the obstacles once; a generator is not
    used up before the sonar and the judge get it."""
    from pydrake.systems.framework import DiagramBuilder
    from drake_adaptive.geometry.obstacles import Circle
    from drake_adaptive.loop.robots import add_adaptive_robot
    robot = add_adaptive_robot(
        DiagramBuilder(), name="r", start=[0.0, 0.0, 0.0],
        obstacles=(c for c in [Circle(center=(1.0, 0.0), radius=0.2)]))
    assert len(robot.obstacles) == 1
    assert robot.sonar.measure((0.0, 0.0, 0.0)).min() < 0.65


def test_simulate_robots_names_a_robot_that_is_not_one():
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource
    from drake_adaptive.loop.simulate import simulate_robots
    builder = DiagramBuilder()
    builder.AddSystem(ConstantVectorSource([0.0]))
    with pytest.raises(TypeError, match=r"robots\[0\] must be an "
                       "AdaptiveRobot"):
        simulate_robots(builder.Build(), ["r0"], t_max=1.0)


def test_the_reachability_cache_is_read_and_keyed_by_content(tmp_path):
    """A world's reachability comes from --out/reachability.json when its
    key (world file hash, body radius, goal tolerance) is there: a
    planted entry (unreachable) shows in the row; after the world file
    changes, the entry no longer applies."""
    from drake_adaptive.benchmarks.reach_cache import barn_key
    folder = _barn_copy(tmp_path, indices=(0,))
    out = tmp_path / "out"
    out.mkdir()
    key = barn_key(str(folder), 0, None, ["t_max=5"])
    (out / "reachability.json").write_text(json.dumps({"entries": {key: {
        "reachable": False, "certain": True, "shortest_length": None}}}))
    args = ["barn", folder, "--worlds", "0", "--workers", "1", "--json",
            "--quiet", "--set", "t_max=5", "--out", out]
    proc, _ = _run(args, timeout=60)
    row = json.loads(proc.stdout.splitlines()[0])
    assert row["reachable"] is False and row["shortest_length"] is None
    # Another file (world 2's obstacles): another key, computed afresh.
    shutil.copy(os.path.join(DATA, "world_2.world"), folder / "world_0.world")
    shutil.rmtree(out)
    out.mkdir()
    (out / "reachability.json").write_text(json.dumps({"entries": {key: {
        "reachable": False, "certain": True, "shortest_length": None}}}))
    proc, _ = _run(args, timeout=60)
    row = json.loads(proc.stdout.splitlines()[0])
    assert row["reachable"] is True and row["shortest_length"] > 5.0
    cache = json.loads((out / "reachability.json").read_text())["entries"]
    assert len(cache) == 2


def test_a_damaged_reachability_cache_is_one_line(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    for body, words in (("{", "not JSON"),
                        ('{"entries": {"k": {"reachable": 1}}}',
                         "entry 'k': expected reachable")):
        (out / "reachability.json").write_text(body)
        _one_line(["barn", DATA, "--worlds", "0", "--out", out, "--quiet"],
                  words)
        assert (out / "reachability.json").read_text() == body


# --- 8. Every setting, count and range checked before anything runs ------

HUGE = "1" + "0" * 400
"""A 400-digit integer."""


@pytest.mark.parametrize("setting, words", [
    ("planner.d_s=-1", "planner.d_s: must be > 0, got -1"),
    ("planner.d_s=nan", "planner.d_s: must be a finite number, got nan"),
    ("planner.d_s=inf", "planner.d_s: must be a finite number, got inf"),
    ("planner.d_s=1e308", "planner.d_s: the safety distance"),
    ("planner.dt=0", "planner.dt: must be > 0, got 0"),
    ("t_max=1e308", "more than the 1,000,000 a run may have"),
    ("robot.v_max=1e-300", "exceeds the wheel limit robot.v_max = 1e-300"),
    ("noise.seed=-1", "noise.seed: must be >= 0, got -1"),
    ("robot.v_max=50", "more than half a turn"),
    ("noise.seed=" + HUGE, "noise.seed"),
], ids=["d_s-negative", "nan", "inf", "1e308", "dt-0", "t_max-1e308",
        "v_max-1e-300", "seed-negative", "turn-per-period", "seed-400"])
def test_barn_settings_are_refused_before_any_world_runs(tmp_path, setting,
                                                         words):
    """One line and exit 2 (before: an ``error`` row per world, exit 1,
    the reason only in ``--json``); nothing on stdout, no row written."""
    out = tmp_path / "out"
    proc = _one_line(["barn", DATA, "--worlds", "0,2", "--workers", "1",
                      "--quiet", "--set", setting, "--out", out], words)
    assert proc.stdout == ""
    assert not out.exists() or not list(out.iterdir())


@pytest.mark.parametrize("args, words", [
    (["random", "-n", "1", "--t-max", "1e308", "--quiet"],
     "--t-max: 1e+308 s at planner.dt = 0.1 s"),
    (["compare", "--out", "{tmp}/c", "--suites", "random", "--random", "0",
      "--quiet"], "--random 0: the random suite needs at least one world"),
    (["bench", "--barn", "/nonexistent"], "--barn /nonexistent: no such "
     "folder"),
    (["bench", "--barn", DATA, "--barn-worlds", "0:10"], "7 of 10 worlds "
     "missing"),
    (["barn", DATA, "--worlds", "0:" + "1" + "0" * 20], "--worlds"),
    (["barn", DATA, "--worlds", HUGE], "--worlds"),
    (["compare", "--out", "{tmp}/c", "--suites", "barn", "--barn", DATA,
      "--barn-worlds", "0:" + "1" + "0" * 20], "--barn-worlds"),
    (["crossing", "--robots", "1:" + "1" + "0" * 20], "--robots"),
    (["crossing", "--robots", HUGE], "--robots"),
    (["crossing", "--rotations", HUGE], "--rotations"),
    (["compare", "--out", "{tmp}/c", "--random", HUGE], "--random"),
    (["simulate", "scenarios/fig7_four_squares.yaml", "--realtime-rate",
      "1e-9"],
     "--realtime-rate: expected 0 (as fast as possible) or a rate >= 0.01"),
], ids=["random-t-max", "compare-random-0", "bench-no-barn",
        "bench-barn-missing", "worlds-1e20", "worlds-400-digits",
        "barn-worlds-1e20", "robots-1e20", "robots-400-digits",
        "rotations-400-digits", "random-400-digits", "realtime-rate"])
def test_counts_ranges_and_rates_are_one_line(tmp_path, args, words):
    root = os.path.join(os.path.dirname(__file__), "..")
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    _one_line(args, words, cwd=root)
    assert not (tmp_path / "c" / "comparison.md").exists()


def test_400_digit_integers_in_tables_and_caches_are_one_line(tmp_path):
    """``--barn-results``, ``rows.jsonl`` and ``reachability.json`` holding
    a 400-digit integer: refused as they are read (an OverflowError
    traceback before)."""
    results = tmp_path / "barn_paper.json"
    results.write_text('{"set": [], "runs": [{"suite": "barn", "world": '
                       '"barn_0", "sim_time": ' + HUGE + "}]}")
    _one_line(["compare", "--out", tmp_path / "o", "--suites", "barn",
               "--barn", DATA, "--barn-worlds", "0", "--planners", "paper",
               "--barn-results", results, "--quiet"],
              "an integer of 401 digits (at most 19)")
    out = tmp_path / "out"
    out.mkdir()
    header = json.dumps({"format": "drake-adaptive barn rows 1",
                         "planner": "paper", "set": [], "body_radius": None})
    rows = out / "barn_paper.rows.jsonl"
    rows.write_text(header + '\n{"row": {"sim_time": ' + HUGE + "}}\n")
    _one_line(["barn", DATA, "--worlds", "0", "--out", out, "--quiet"],
              "line 2: not JSON (an integer of 401 digits")
    rows.unlink()
    cache = out / "reachability.json"
    cache.write_text('{"entries": {"k": {"reachable": true, "certain": '
                     'true, "shortest_length": ' + HUGE + "}}}")
    _one_line(["barn", DATA, "--worlds", "0", "--out", out, "--quiet"],
              "an integer of 401 digits")


@pytest.fixture
def garbage_server():
    """A loopback peer that sends Dask's handshake word among garbage
    (so that ``check_scheduler`` lets it through to ``Client``), then
    holds the connection; stops after 60 s."""
    import socket
    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen(8)
    listener.settimeout(0.5)
    stop = threading.Event()
    held = []

    def serve():
        while not stop.is_set():
            try:
                conn, _ = listener.accept()
            except OSError:
                continue
            held.append(conn)
            try:
                conn.sendall(bytes(8) + b"pickle-protocol" + b"\xff" * 64)
            except OSError:
                pass
    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    timer = threading.Timer(60.0, stop.set)
    timer.start()
    yield f"tcp://127.0.0.1:{listener.getsockname()[1]}"
    stop.set()
    timer.cancel()
    thread.join(5.0)
    for conn in held:
        conn.close()
    listener.close()


def test_a_scheduler_sending_garbage_is_one_line_and_nothing_after(
        garbage_server):
    """The error line, then nothing: no "Exception ignored in: Client.
    __del__ ... TimeoutError" at exit (the half-made Client is closed
    before the line is printed)."""
    proc = _one_line(["random", "-n", "2", "--scheduler", garbage_server,
                      "--quiet"], "cannot connect within 5 s")
    assert "Exception ignored" not in proc.stderr
