"""The closed loop of the paper for one start of a scenario, as one Drake
diagram: :func:`add_adaptive_robot` with the scenario's parameters, noise
and loggers, and the robot's signals exported."""

import operator

from pydrake.systems.framework import DiagramBuilder

from drake_adaptive.loop.robots import add_adaptive_robot, connect_loop
from drake_adaptive.worlds.scenario import Scenario

__all__ = ["build_diagram", "check_start_index", "connect_loop"]


def check_start_index(scenario: Scenario, start_index) -> int:
    """``start_index`` as an int, or ValueError naming it."""
    count = len(scenario.starts)
    if isinstance(start_index, bool):
        raise ValueError(f"start_index must be an integer, got {start_index!r}")
    try:
        start_index = operator.index(start_index)
    except TypeError:
        raise ValueError(f"start_index must be an integer, got "
                         f"{start_index!r}") from None
    if not 0 <= start_index < count:
        raise ValueError(
            f"start_index {start_index} is out of range: scenario "
            f"{scenario.name!r} has {count} start(s)"
            + (f", 0...{count - 1}" if count else ""))
    return int(start_index)


def check_scenario_input(scenario: Scenario) -> None:
    """A scenario built or changed in Python gets the checks a YAML file
    gets (``ScenarioValidationError``, a ValueError, naming the field)."""
    if not isinstance(scenario, Scenario):
        raise TypeError(f"expected a Scenario, got {type(scenario).__name__}")
    from drake_adaptive.worlds.validation import validate_scenario
    validate_scenario(scenario, scenario.name or "<python>")


def build_diagram(scenario: Scenario, start_index: int = 0, *,
                  log: bool = True):
    """The closed loop of the paper for one start of ``scenario``.

    Subsystems are named ``plant``, ``sonar``, ``planner``, ``controller``
    and ``goal`` (a constant source feeding the planner's ``goal`` port);
    with ``log`` also ``pose_log``, ``mode_log``, ``ranges_log``,
    ``wheel_log`` and ``goal_log`` (VectorLogSinks sampled every planner
    period). The diagram exports the ``pose``, ``mode``, ``ranges``, ``reference`` and
    ``wheel_velocities`` signals as output ports of the same names.

    When ``scenario.noise`` turns it on, ``odometry`` (an
    :class:`OdometryDrift`) stands between the plant's pose and the planner
    and controller, and ``range_noise`` (a :class:`NoisyRanges`) between
    the sonar and the planner. ``pose`` and ``ranges`` (exported and
    logged) stay the true ones: the judge works on the true pose.

    The scenario is checked first as a scenario file would be
    (``validate_scenario``), and ``start_index`` must name one of its
    starts: both raise a ValueError naming the field.
    """
    check_scenario_input(scenario)
    start_index = check_start_index(scenario, start_index)
    builder = DiagramBuilder()
    robot = add_adaptive_robot(
        builder, name="", start=scenario.starts[start_index],
        goal=scenario.goal, obstacles=scenario.obstacles,
        robot=scenario.robot, sonar=scenario.sonar,
        planner=scenario.planner, controller=scenario.controller,
        noise=scenario.noise, log=log, kind=scenario.planner_kind)
    builder.ExportOutput(robot.pose, "pose")
    builder.ExportOutput(robot.mode, "mode")
    builder.ExportOutput(robot.ranges, "ranges")
    builder.ExportOutput(robot.reference, "reference")
    builder.ExportOutput(robot.wheel_velocities, "wheel_velocities")
    diagram = builder.Build()
    diagram.set_name(scenario.name or "adaptive_path_planning")
    return diagram
