"""drake-adaptive: the adaptive path planner of Wai & Liu as Drake systems.

The four systems of the closed loop, their parameters, scenario loading,
and the builder and simulator for the paper's experiments.
"""

from drake_adaptive.controller import PIController
from drake_adaptive.diagram import build_diagram
from drake_adaptive.geometry import Box, Circle, Polygon
from drake_adaptive.mode import Mode
from drake_adaptive.params import (
    ControllerParams, PlannerParams, RobotParams, SonarParams)
from drake_adaptive.planner import AdaptivePathPlanner
from drake_adaptive.plant import DifferentialDrivePlant
from drake_adaptive.scenario import Scenario, ScenarioError, load_scenario
from drake_adaptive.simulate import SimulationResult, StuckRule, simulate
from drake_adaptive.sonar import SonarRing

__all__ = [
    "AdaptivePathPlanner", "Box", "Circle", "ControllerParams",
    "DifferentialDrivePlant", "Mode", "PIController", "PlannerParams",
    "Polygon", "RobotParams", "Scenario", "ScenarioError",
    "SimulationResult", "SonarParams", "SonarRing", "StuckRule",
    "build_diagram", "load_scenario", "simulate",
]
