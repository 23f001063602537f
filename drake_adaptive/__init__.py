"""drake-adaptive: the adaptive path planner of Wai & Liu as Drake systems.

The four systems of the closed loop, their parameters, scenario loading,
and the builder and simulator for the paper's experiments; for embedding
in other diagrams, the SceneGraph sonar, worlds as MultibodyPlant geometry,
a shipped MultibodyPlant robot model and a helper that adds whole robots,
kinematic or in a MultibodyPlant (see docs/embedding.md).
"""

from drake_adaptive.systems.controller import PIController, PIController_
from drake_adaptive.loop.diagram import build_diagram
from drake_adaptive.geometry.obstacles import Box, Circle, Polygon
from drake_adaptive.mode import Mode
from drake_adaptive.params import (
    ControllerParams, PlannerParams, RobotParams, SonarParams)
from drake_adaptive.planners.paper import AdaptivePathPlanner
from drake_adaptive.systems.plant import (
    DifferentialDrivePlant, DifferentialDrivePlant_)
from drake_adaptive.systems.robot_geometry import RobotBodyGeometry
from drake_adaptive.loop.linearize import (
    ClosedLoopLinearization, linearize_tracking_loop)
from drake_adaptive.loop.robots import AdaptiveRobot, add_adaptive_robot
from drake_adaptive.worlds.scenario import Scenario, ScenarioError, load_scenario
from drake_adaptive.worlds.paper_scenarios import (
    paper_scenario_paths, paper_scenarios)
from drake_adaptive.worlds.validation import validate_scenario
from drake_adaptive.loop.judge import OUTCOMES
from drake_adaptive.loop.rows import RunRow
from drake_adaptive.loop.simulate import (
    SimulationResult, StuckRule, simulate, simulate_robots)
from drake_adaptive.systems.scenegraph_sonar import SceneGraphSonarRing
from drake_adaptive.systems.sonar import SonarRing
from drake_adaptive.worlds.multibody import (
    SDF_WORLDS, add_floor, add_obstacles, add_robot_model, add_scenario_world,
    add_sdf_world, robot_model_path, sdf_world_path, write_sdf)
from drake_adaptive.planners import make_planner, planner_names
from drake_adaptive.params import WheelDriveParams
from drake_adaptive.systems.multibody_drive import (
    WheelSpeedDrive, WheelSpeedDrive_)
from drake_adaptive.systems.multibody_pose import (
    PlanarBodyPose, PlanarBodyPose_)

__all__ = [
    "AdaptivePathPlanner", "AdaptiveRobot", "Box", "Circle",
    "ClosedLoopLinearization",
    "ControllerParams", "DifferentialDrivePlant", "DifferentialDrivePlant_",
    "Mode", "OUTCOMES", "PIController", "PIController_", "PlannerParams",
    "Polygon",
    "RobotBodyGeometry", "RobotParams", "RunRow", "Scenario",
    "ScenarioError",
    "SceneGraphSonarRing", "SimulationResult", "SonarParams", "SonarRing",
    "StuckRule", "add_adaptive_robot", "add_obstacles", "add_scenario_world",
    "add_sdf_world", "build_diagram", "linearize_tracking_loop",
    "load_scenario", "paper_scenario_paths", "paper_scenarios", "simulate",
    "simulate_robots", "validate_scenario", "write_sdf",
    # MultibodyPlant robots (docs/embedding.md) and the planner registry.
    "PlanarBodyPose", "PlanarBodyPose_", "SDF_WORLDS", "WheelDriveParams",
    "WheelSpeedDrive", "WheelSpeedDrive_",
    "add_floor", "add_robot_model", "make_planner", "planner_names",
    "robot_model_path", "sdf_world_path",
]
