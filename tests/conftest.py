import os
import pathlib

import pytest

from drake_adaptive.worlds.paper_scenarios import PAPER_SCENARIO_NAMES

ROOT = pathlib.Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"
PAPER = list(PAPER_SCENARIO_NAMES)  # The one list is the package's.

os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture
def paper_scenario_path():
    return lambda name: SCENARIOS / f"{name}.yaml"
