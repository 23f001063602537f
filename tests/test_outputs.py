"""No file a user did not name is written or replaced: safe figure names,
output paths checked before anything is simulated (one line, exit 2)."""

import os

import pytest


from drake_adaptive.viz.outputs import plan_figure_files, safe_stem
from drake_adaptive.worlds.scenario import load_scenario

from conftest import SCENARIOS

FIG10 = (SCENARIOS / "fig10_mixed_shapes.yaml").read_text()


def _scenario(folder, file_name, name):
    path = folder / file_name
    path.write_text(FIG10.replace("name: fig10_mixed_shapes",
                                  f"name: {name!r}"))
    return path


def _one_line_exit_2(run):
    assert run.returncode == 2, (run.returncode, run.stderr)
    assert len(run.stderr.strip().splitlines()) == 1, run.stderr
    assert "Traceback" not in run.stderr
    # Refused before anything ran: no progress line, no table.
    assert run.stdout == ""


@pytest.mark.parametrize("name, stem", [
    ("/tmp/x/victim", "tmp_x_victim"), ("../x", "x"), ("a/b", "a_b"),
    ("..", "scenario"), ("", "scenario"), ("C:\\evil", "C_evil"),
    (".hidden", "hidden"), ("fig8 (copy)", "fig8_copy_")])
def test_safe_stem(name, stem):
    assert safe_stem(name) == stem
    assert os.sep not in safe_stem(name) and not safe_stem(name).startswith(
        ".")


def test_two_scenarios_of_one_name_get_two_sets_of_files(tmp_path):
    a = load_scenario(_scenario(tmp_path, "a.yaml", "w"))
    b = load_scenario(_scenario(tmp_path, "b.yaml", "w"))
    c = load_scenario(_scenario(tmp_path, "c.yaml", "w_s1_series"))
    plan = plan_figure_files([(a, 0), (b, 0), (c, 0)], tmp_path / "out")
    names = [os.path.basename(p) for entry in plan for p in entry.paths]
    assert names == ["w.png", "w_s1_series.png", "w-2.png",
                     "w-2_s1_series.png", "w_s1_series-2.png",
                     "w_s1_series-2_s1_series.png"]
    assert len(set(names)) == len(names)
    assert {os.path.dirname(p) for e in plan for p in e.paths} == {
        str(tmp_path / "out")}


def test_plot_dir_names_stay_in_the_folder(cli, tmp_path):
    # A victim file outside the folder, named as a scenario's name.
    victim = tmp_path / "victim.png"
    victim.write_bytes(b"precious")
    files = [_scenario(tmp_path, "v.yaml", str(tmp_path / "victim")),
             _scenario(tmp_path, "t.yaml", "../x"),
             _scenario(tmp_path, "s.yaml", "a/b"),
             _scenario(tmp_path, "w1.yaml", "w"),
             _scenario(tmp_path, "w2.yaml", "w")]
    out = tmp_path / "plots"
    run = cli("simulate", *files, "--t-max", "1", "--plot-dir", out,
               "--quiet")
    assert run.returncode == 1, run.stderr  # timeouts, by design
    assert run.stderr == ""  # --quiet: no progress lines at all
    assert victim.read_bytes() == b"precious"
    assert not (tmp_path / "x.png").exists()
    written = sorted(os.listdir(out))
    stems = [f"{tmp_path}/victim".replace("/", "_").lstrip("_"), "x",
             "a_b", "w", "w-2"]
    assert written == sorted(
        n for s in stems for n in (f"{s}.png", f"{s}_s1_series.png"))
    assert sorted(os.listdir(tmp_path)) == sorted(
        ["victim.png", "plots"] + [f.name for f in files])

    # Again: the files exist and the user did not name them.
    before = {n: (out / n).stat().st_mtime_ns for n in written}
    again = cli("simulate", files[3], "--t-max", "1", "--plot-dir", out)
    _one_line_exit_2(again)
    assert "w.png" in again.stderr and "--force" in again.stderr
    assert {n: (out / n).stat().st_mtime_ns for n in written} == before
    forced = cli("simulate", files[3], "--t-max", "1", "--plot-dir", out,
                  "--force", "--quiet")
    assert forced.returncode == 1, forced.stderr
    assert (out / "w.png").stat().st_mtime_ns != before["w.png"]


def test_diagram_keeps_a_dot_file_it_was_not_given(cli, tmp_path):
    dot = tmp_path / "loop.dot"
    dot.write_text("mine")
    run = cli("diagram", "-o", tmp_path / "loop.svg")
    _one_line_exit_2(run)
    assert "loop.dot" in run.stderr and "--force" in run.stderr
    assert dot.read_text() == "mine"
    assert not (tmp_path / "loop.svg").exists()
    # Named, it is replaced; with --force, too.
    assert cli("diagram", "-o", dot).returncode == 0
    assert dot.read_text().startswith("digraph")
    dot.write_text("mine")
    forced = cli("diagram", "-o", tmp_path / "loop.svg", "--force")
    assert forced.returncode in (0, 1)  # 1: no Graphviz to render the SVG
    assert dot.read_text().startswith("digraph")


@pytest.mark.parametrize("command", ["plot", "animate", "diagram"])
def test_output_that_is_a_folder_or_cannot_be_written(cli, tmp_path, command):
    suffix = {"plot": ".png", "animate": ".html", "diagram": ".svg"}[command]
    folder = tmp_path / f"dir{suffix}"
    folder.mkdir()
    scenario = SCENARIOS / "fig10_mixed_shapes.yaml"
    run = cli(command, scenario, "-o", folder)
    _one_line_exit_2(run)
    assert "is a folder" in run.stderr
    # /proc takes no new files, not even from root.
    run = cli(command, scenario, "-o", f"/proc/out{suffix}")
    _one_line_exit_2(run)
    assert "cannot write in /proc" in run.stderr
    run = cli(command, scenario, "-o", tmp_path / "nope" / f"x{suffix}")
    _one_line_exit_2(run)
    assert "no such folder" in run.stderr


def test_start_is_numbered_as_in_the_figures(cli, tmp_path):
    # --start 2 is S2 (Python's start_index 1), everywhere.
    scenario = SCENARIOS / "fig8_u_shapes.yaml"
    run = cli("simulate", scenario, "--start", "2", "--t-max", "1",
               "--json", "--quiet")
    assert run.returncode == 1, run.stderr
    assert '"start_index": 1' in run.stdout
    table = cli("simulate", scenario, "--start", "2", "--t-max", "1",
                 "--quiet")
    assert " S2 " in table.stdout
    bad = cli("simulate", scenario, "--start", "0")
    _one_line_exit_2(bad)
    assert "S1..S2 (--start 1..2)" in bad.stderr


# --- No output through a link; no two outputs in one file -----------------

def _victim(tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_bytes(b"precious")
    return victim


def test_plot_dir_with_force_does_not_write_through_a_link(cli, tmp_path):
    """``--force`` replaces the figures the user did not name, never a
    file a link in the folder points at."""
    victim = _victim(tmp_path)
    out = tmp_path / "plots"
    out.mkdir()
    (out / "w.png").symlink_to(victim)
    scenario = _scenario(tmp_path, "w.yaml", "w")
    run = cli("simulate", scenario, "--t-max", "1", "--plot-dir", out,
              "--force", "--quiet")
    _one_line_exit_2(run)
    assert "w.png is a symbolic link" in run.stderr
    assert victim.read_bytes() == b"precious"


@pytest.mark.parametrize("command, name", [
    ("plot", "x.png"), ("animate", "x.html"), ("diagram", "x.dot"),
    ("diagram", "x.svg")])
def test_no_named_output_is_written_through_a_link(cli, tmp_path, command,
                                                   name):
    victim = _victim(tmp_path)
    link = tmp_path / name
    # diagram -o x.svg writes x.dot beside it: that one is the link.
    (tmp_path / ("x.dot" if name == "x.svg" else name)).symlink_to(victim)
    scenario = SCENARIOS / "fig10_mixed_shapes.yaml"
    extra = ["--force"] if command == "diagram" else []
    run = cli(command, scenario, "-o", link, "--t-max", "1", *extra) \
        if command != "diagram" else cli(command, scenario, "-o", link,
                                         *extra)
    _one_line_exit_2(run)
    assert "is a symbolic link" in run.stderr
    assert victim.read_bytes() == b"precious"


def test_open_output_refuses_a_link_at_the_write_itself(tmp_path):
    """The rule in one place (viz/outputs.py): even a link that appears
    after the checks is refused when the file is opened, with --force."""
    from drake_adaptive.viz.outputs import open_output
    victim = _victim(tmp_path)
    link = tmp_path / "x.png"
    link.symlink_to(victim)
    for force in (True, False):
        with pytest.raises(OSError, match="symbolic link"):
            open_output(link, force=force)
    assert victim.read_bytes() == b"precious"
    with open_output(tmp_path / "y.png") as f:
        f.write(b"new")
    assert (tmp_path / "y.png").read_bytes() == b"new"


@pytest.mark.parametrize("second", ["x.png", "X.PNG", "sub/../x.png"])
def test_two_outputs_naming_one_file_are_refused(cli, tmp_path, second):
    (tmp_path / "sub").mkdir()
    scenario = SCENARIOS / "fig10_mixed_shapes.yaml"
    run = cli("plot", scenario, "-o", tmp_path / "x.png", "--time-series",
              tmp_path / second, "--t-max", "1")
    _one_line_exit_2(run)
    assert "name one file" in run.stderr
    assert not (tmp_path / "x.png").exists()


@pytest.mark.parametrize("args", [["simulate", "--help"], ["--help"],
                                  ["planners"]])
def test_a_failed_write_to_stdout_is_an_error(args):
    """``--help > /dev/full`` exited 0 with the help lost."""
    import subprocess
    import sys
    with open("/dev/full", "w") as full:
        proc = subprocess.run([sys.executable, "-m", "drake_adaptive.cli",
                               *args], stdout=full, stderr=subprocess.PIPE,
                              text=True, timeout=60)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.splitlines() == [
        "drake-adaptive: error: output: No space left on device"]
def test_two_planners_figures_of_one_world_never_share_a_name(cli, tmp_path):
    # The same world and folder, the paper planner then extended: two
    # sets of files, each titled with what made it.
    import matplotlib.image
    world = _scenario(tmp_path, "three.yaml", "my_three")
    out = tmp_path / "plots"
    for planner in ("paper", "extended"):
        run = cli("simulate", world, "--start", "1", "--t-max", "2",
                  "--plot-dir", out, "--planner", planner, "--quiet")
        assert run.returncode == 1, run.stderr  # timeouts: t_max 2 s
    assert sorted(os.listdir(out)) == [
        "my_three.png", "my_three_extended.png",
        "my_three_extended_s1_series.png", "my_three_s1_series.png"]
    for name in os.listdir(out):
        assert matplotlib.image.imread(out / name).shape[0] > 500


def test_figure_names_and_titles_say_the_planner_and_robot(tmp_path):
    from drake_adaptive.viz.outputs import made_by, made_by_text
    a = load_scenario(_scenario(tmp_path, "a.yaml", "w"))
    b = load_scenario(_scenario(tmp_path, "b.yaml", "w"))
    b.planner_kind = "vfh"
    assert made_by(a) == [] and made_by_text(a) == ""
    assert made_by(b, "multibody") == ["vfh", "multibody"]
    assert made_by_text(b, "multibody") == " (planner vfh, multibody robot)"
    assert made_by_text(a, "multibody") == " (multibody robot)"
    plan = plan_figure_files([(a, 0), (b, 0)], tmp_path / "out",
                             robot="multibody")
    names = [os.path.basename(p) for entry in plan for p in entry.paths]
    assert names == ["w_multibody.png", "w_multibody_s1_series.png",
                     "w_vfh_multibody.png", "w_vfh_multibody_s1_series.png"]
    from drake_adaptive.viz.figures import plot_time_series, plot_trajectories
    from drake_adaptive import simulate
    run = simulate(b, 0, t_max=1.0)
    figure = plot_trajectories(b, [run], robot="multibody")
    assert figure.axes[0].get_title(loc="left").endswith(
        "(planner vfh, multibody robot)")
    series = plot_time_series(b, run)
    assert "w (planner vfh), start S1" in series._suptitle.get_text()
