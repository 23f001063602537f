"""Progress of the long commands: on a pseudo-terminal a bar counts k/N
before the command ends; off a terminal plain lines; ``--quiet`` nothing;
per-run lines only with ``--verbose``; summaries within 100 columns."""

import io
import os
import pty
import re
import select
import subprocess
import sys
import textwrap

import pytest

from drake_adaptive.engine.progress import WIDTH, Progress, short_counts

DATA = os.path.join(os.path.dirname(__file__), "data", "barn")
CLI = [sys.executable, "-m", "drake_adaptive.cli"]
SMALL = ["--size", "4", "--max-obstacles", "5", "--t-max", "100"]
"""Random worlds of a second or less each (test_batch's)."""


def _on_a_terminal(args, timeout=300):
    """Runs ``drake-adaptive ARGS`` with stdout and stderr on a new
    pseudo-terminal, left unsized (0 x 0, as many IDE terminals are); returns
    (status, everything it wrote, as text)."""
    leader, follower = pty.openpty()
    proc = subprocess.Popen(CLI + [str(a) for a in args], stdin=follower,
                            stdout=follower, stderr=follower,
                            close_fds=True)
    os.close(follower)
    chunks = []
    try:
        while True:
            ready, _, _ = select.select([leader], [], [], timeout)
            assert ready, "no output for %d s: %r" % (timeout, chunks[-3:])
            try:
                chunk = os.read(leader, 65536)
            except OSError:  # EIO: the child closed the terminal.
                break
            if not chunk:
                break
            chunks.append(chunk)
        proc.wait(timeout=timeout)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        os.close(leader)
    return proc.returncode, b"".join(chunks).decode("utf-8", "replace")


def _counts_before(text, total, end):
    """The k of every ``k/total`` the bar drew before ``end`` (the first
    line of the summary)."""
    cut = text.index(end)
    return {int(k) for k in re.findall(rf"(\d+)/{total} \[", text[:cut])}


@pytest.mark.slow
def test_random_on_a_terminal_counts_k_of_8_before_its_summary():
    status, text = _on_a_terminal(["random", "-n", "8", "--seed", "10000",
                                   "--workers", "1", *SMALL])
    assert status == 1, text  # 10001 and 10002 time out.
    seen = _counts_before(text, 8, "8 random worlds")
    assert seen & set(range(1, 8)), text
    # The outcomes so far, beside the count (tqdm's postfix).
    assert re.search(r"\d/8 \[[^]]*ok \d", text), text
    # Per-run lines only with --verbose.
    assert "  seed 10001:" not in text


@pytest.mark.slow
def test_compare_on_a_terminal_counts_k_of_8(tmp_path):
    status, text = _on_a_terminal(["compare", "--out", tmp_path / "o",
                                   "--suites", "random", "--random", "8",
                                   "--planners", "paper", "--workers",
                                   "1"])
    assert status == 0, text
    assert _counts_before(text, 8, "wrote ") & set(range(1, 8)), text


@pytest.mark.slow
def test_barn_on_a_terminal_counts_worlds(tmp_path):
    status, text = _on_a_terminal(["barn", DATA, "--worlds", "0,2,4",
                                   "--workers", "1", "--set", "t_max=20"])
    assert status in (0, 1), text
    assert _counts_before(text, 3, "world ") & {1, 2}, text
    assert "world/s" in text or "s/world" in text  # The bar counts worlds.


@pytest.mark.slow
def test_sweep_on_a_terminal_counts_runs(tmp_path):
    spec = tmp_path / "spec.yaml"
    spec.write_text(textwrap.dedent("""\
        worlds:
          random: {seeds: {first: 10000, count: 4}, size: 4.0,
                   max_obstacles: 5}
        set: {t_max: 100.0}
        """))
    status, text = _on_a_terminal(["sweep", spec, "--out", tmp_path / "o",
                                   "--workers", "1"])
    assert status == 1, text  # 10001 and 10002 time out.
    assert _counts_before(text, 4, "sweep ") & {1, 2, 3}, text


def _piped(args):
    return subprocess.run(CLI + [str(a) for a in args], capture_output=True,
                          text=True, timeout=300)


@pytest.mark.slow
def test_off_a_terminal_plain_lines_quiet_nothing_verbose_each_run():
    args = ["random", "-n", "4", "--seed", "10000", "--workers", "1", *SMALL]
    plain = _piped(args)
    assert "\r" not in plain.stderr
    lines = plain.stderr.splitlines()
    assert lines and all(re.fullmatch(r"\[\d/4\] .*", x) for x in lines), (
        lines)
    assert lines[-1].startswith("[4/4] ok 2 time 2; ")
    assert "left" in lines[0]  # The time left, while runs remain.
    assert _piped(args + ["--quiet"]).stderr == ""
    verbose = _piped(args + ["--verbose"]).stderr.splitlines()
    assert "  seed 10001: timeout: t_max = 100 s passed" in verbose
    for line in plain.stdout.splitlines():
        assert len(line) <= WIDTH, line


def test_lines_mode_writes_every_step_and_the_end():
    out = io.StringIO()
    shown = Progress(40, mode="lines", stream=out)
    for k in range(40):
        shown.update("reached" if k % 4 else "timeout")
    shown.close()
    lines = out.getvalue().splitlines()
    # A line every 5 % (2 runs) of 40: 20 lines, the last the end.
    assert len(lines) == 20
    assert lines[-1].startswith("[40/40] ok 30 time 10; ")
    assert "left" not in lines[-1] and "left" in lines[0]


def test_off_mode_writes_nothing_and_say_needs_verbose():
    out = io.StringIO()
    shown = Progress(2, mode="off", verbose=True, stream=out)
    shown.update("reached")
    shown.say("one")
    shown.write("two")
    assert out.getvalue() == ""
    out = io.StringIO()
    Progress(2, mode="lines", stream=out).say("not without verbose")
    assert out.getvalue() == ""
    Progress(2, mode="lines", verbose=True, stream=out).say("with")
    assert out.getvalue() == "with\n"


def test_short_counts_order_and_unknown_outcomes():
    assert short_counts({"timeout": 2, "reached": 3, "odd": 1,
                         "collision": 0}) == "ok 3 time 2 odd 1"
    with pytest.raises(ValueError):
        Progress(1, mode="fancy")


def test_a_long_run_shows_its_simulated_time_and_stays_the_same_run():
    """``simulate(on_time=...)`` advances in steps of ON_TIME_EVERY to
    report the simulated time (what a multibody simulate shows while a
    run goes on); the run is the one without it, bit for bit."""
    import numpy as np
    import drake_adaptive as da
    from drake_adaptive.loop.simulate import ON_TIME_EVERY
    scenario = da.load_scenario(os.path.join(
        os.path.dirname(__file__), "..", "scenarios", "fig7_four_squares.yaml"))
    for robot, t_max in (("kinematic", 40.0), ("multibody", 1.5)):
        heard = []
        plain = da.simulate(scenario, 1, t_max=t_max, robot=robot)
        shown = da.simulate(scenario, 1, t_max=t_max, robot=robot,
                            on_time=heard.append)
        assert shown.outcome == plain.outcome and shown.reason == plain.reason
        np.testing.assert_array_equal(shown.poses, plain.poses)
        np.testing.assert_array_equal(shown.wheel_velocities,
                                      plain.wheel_velocities)
        assert heard == sorted(heard) and heard[-1] == pytest.approx(
            shown.sim_time if shown.outcome != "timeout" else t_max)
        assert heard[0] == pytest.approx(ON_TIME_EVERY)
    with pytest.raises(TypeError, match="on_time"):
        da.simulate(scenario, 1, t_max=1.0, on_time="yes")


def test_running_text_beside_the_bar_and_as_a_line_off_a_terminal(
        monkeypatch):
    from drake_adaptive.engine import progress
    stream = io.StringIO()
    bar = Progress(2, mode="bar", stream=stream)
    bar.update("reached")
    bar.running("fig7 S2: t = 12 of 250 s")
    bar.close()
    assert "ok 1 | fig7 S2: t = 12 of 250 s" in stream.getvalue()
    monkeypatch.setattr(progress, "LINE_SECONDS", 0.0)
    stream = io.StringIO()
    lines = Progress(2, mode="lines", stream=stream)
    lines.running("fig7 S2: t = 3 of 250 s")
    assert stream.getvalue() == "  fig7 S2: t = 3 of 250 s\n"
    stream = io.StringIO()
    Progress(2, mode="off", stream=stream).running("t = 3 s")
    assert stream.getvalue() == ""
