import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"
PAPER = ["fig7_four_squares", "fig8_u_shapes", "fig9_cluttered_maze",
         "fig10_mixed_shapes"]

os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture
def paper_scenario_path():
    return lambda name: SCENARIOS / f"{name}.yaml"
