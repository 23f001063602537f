"""The diagram's graph and the staleness check of the committed graphs."""

import importlib.util
import os
import re
import shutil
import subprocess
import sys

import pytest
from pydrake.systems.framework import DiagramBuilder

import drake_adaptive.loop.diagram
from drake_adaptive import build_diagram, load_scenario
from drake_adaptive.viz.graph import graphviz_dot

from conftest import ROOT, SCENARIOS

DIAGRAMS = ROOT / "diagrams"


@pytest.fixture(scope="module")
def regenerate():
    spec = importlib.util.spec_from_file_location(
        "regenerate", DIAGRAMS / "regenerate.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_committed_graphs_match_the_code(regenerate):
    assert regenerate.stale() == [], (
        "a committed graph in diagrams/ no longer matches what the code "
        "builds: run `make diagrams` and commit the result")


def test_renaming_a_system_makes_the_graph_stale(regenerate, monkeypatch):
    build = drake_adaptive.loop.diagram.build_diagram

    def renamed(*args, **kwargs):
        diagram = build(*args, **kwargs)
        drake_adaptive.loop.diagram.robot_system(
            diagram, "sonar").set_name("sonar_ring")
        return diagram

    monkeypatch.setattr(drake_adaptive.loop.diagram, "build_diagram", renamed)
    assert regenerate.stale() == ["closed_loop", "closed_loop_logged"]


def test_renaming_a_port_makes_the_graph_stale(regenerate, monkeypatch):
    class Builder(DiagramBuilder):
        def ExportOutput(self, output, name=None):
            if name == "mode":
                name = "planner_mode"
            return super().ExportOutput(output, name)

    monkeypatch.setattr(drake_adaptive.loop.diagram, "DiagramBuilder", Builder)
    assert regenerate.stale() == ["closed_loop", "closed_loop_logged"]


def test_dot_text_does_not_depend_on_build_order():
    scenario = load_scenario(SCENARIOS / "fig8_u_shapes.yaml")
    first = graphviz_dot(build_diagram(scenario, 0))
    build_diagram(scenario, 1)  # moves Drake's system-id counter on
    again = graphviz_dot(build_diagram(scenario, 0))
    assert first == again
    assert first.startswith("digraph _1 {")
    # Port names that look like ids are kept.
    assert 'PORT="u0"' in first and 'PORT="y1"' in first


def test_committed_svg_shows_the_committed_dot(regenerate):
    for name in regenerate.SHIPPED:
        dot_path = DIAGRAMS / f"{name}.dot"
        svg = dot_path.with_suffix(".svg").read_text()
        names = re.findall(r"name=(\w+)", dot_path.read_text())
        assert names and all(f"name={n}" in svg for n in names), dot_path


def _cli(args, env=None):
    return subprocess.run([sys.executable, "-m", "drake_adaptive.cli",
                           *args], capture_output=True, text=True, env=env)


def test_cli_without_dot_writes_dot_and_says_how_to_get_it(tmp_path):
    env = dict(os.environ, PATH=os.path.dirname(sys.executable))
    run = _cli(["diagram", "-o", str(tmp_path / "loop.svg")], env=env)
    assert run.returncode == 1
    assert "apt-get install graphviz" in run.stderr
    assert (tmp_path / "loop.dot").read_text().startswith("digraph")
    assert not (tmp_path / "loop.svg").exists()


@pytest.mark.skipif(shutil.which("dot") is None,
                    reason="Graphviz `dot` is not installed")
def test_cli_renders_svg(tmp_path):
    run = _cli(["diagram", str(SCENARIOS / "fig8_u_shapes.yaml"), "-o",
                str(tmp_path / "loop.svg")])
    assert run.returncode == 0, run.stderr
    assert "name=planner" in (tmp_path / "loop.svg").read_text()


def test_cli_refuses_bad_output(tmp_path):
    run = _cli(["diagram", "-o", str(tmp_path / "loop.txt")])
    assert run.returncode == 2
    assert len(run.stderr.strip().splitlines()) == 1
