import os
import pathlib
import types

import pytest

from drake_adaptive.worlds.paper_scenarios import PAPER_SCENARIO_NAMES

ROOT = pathlib.Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"
PAPER = list(PAPER_SCENARIO_NAMES)  # The one list is the package's.

os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture
def paper_scenario_path():
    return lambda name: SCENARIOS / f"{name}.yaml"


@pytest.fixture
def cli(capsys):
    """Runs the command line in this process (fast; the same main() as
    the installed script), returning its exit status and output."""
    from drake_adaptive.cli import main

    def run(*args):
        capsys.readouterr()
        code = main([str(a) for a in args])
        out, err = capsys.readouterr()
        return types.SimpleNamespace(returncode=code, stdout=out, stderr=err)
    return run
