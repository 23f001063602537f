"""The paper's worlds (Figs. 7-10), shipped inside the package.

The YAML files live in ``drake_adaptive/worlds/scenarios/`` (package data,
so they are there after a plain ``pip install``); the source tree's
top-level ``scenarios/`` holds symbolic links to them, for the README's
commands run from a clone.
"""

import importlib.resources
import os

from drake_adaptive.worlds.scenario import Scenario, load_scenario

PAPER_SCENARIO_NAMES = ("fig7_four_squares", "fig8_u_shapes",
                        "fig9_cluttered_maze", "fig10_mixed_shapes")
"""The paper's worlds in figure order: 3 + 1 + 2 + 1 = 7 runs."""


def paper_scenario_paths() -> list[str]:
    """Paths of the paper's scenario files, in figure order, wherever the
    package is installed (never relative to the working folder)."""
    folder = importlib.resources.files("drake_adaptive.worlds") / "scenarios"
    return [os.fspath(folder / f"{name}.yaml")
            for name in PAPER_SCENARIO_NAMES]


def paper_scenarios() -> list[Scenario]:
    """The paper's scenarios, loaded and checked, in figure order."""
    return [load_scenario(path) for path in paper_scenario_paths()]
