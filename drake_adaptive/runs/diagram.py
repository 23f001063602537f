"""Wires plant, sonar ring, planner and controller into one Drake diagram."""

from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from drake_adaptive.params import raise_problems, rate_problems
from drake_adaptive.systems.controller import PIController
from drake_adaptive.systems.noise import NoisyRanges, OdometryDrift
from drake_adaptive.planners import make_planner
from drake_adaptive.systems.plant import DifferentialDrivePlant
from drake_adaptive.worlds.scenario import Scenario
from drake_adaptive.systems.sonar import SonarRing


def connect_loop(builder, *, plant, sonar, planner, controller,
                 estimate=None, ranges=None) -> None:
    """Wires the paper's closed loop among four systems already added to
    ``builder``: the plant's pose feeds the sonar; ``estimate`` (default:
    the plant's pose) feeds the planner and the controller; ``ranges``
    (default: the sonar's) feeds the planner; the planner's reference and
    mode feed the controller, whose wheel speeds drive the plant. The
    planner's ``goal`` input is left to the caller. The four must run at
    one rate (``ValueError`` naming the periods that differ)."""
    raise_problems(rate_problems(_loop_periods(
        plant=plant, sonar=sonar, planner=planner, controller=controller)),
        "connect_loop")
    pose = plant.get_pose_output_port()
    estimate = estimate or pose
    ranges = ranges or sonar.get_ranges_output_port()
    builder.Connect(pose, sonar.get_pose_input_port())
    builder.Connect(estimate, planner.get_pose_input_port())
    builder.Connect(estimate, controller.get_pose_input_port())
    builder.Connect(ranges, planner.get_ranges_input_port())
    builder.Connect(planner.get_reference_output_port(),
                    controller.get_reference_input_port())
    builder.Connect(planner.get_mode_output_port(),
                    controller.get_mode_input_port())
    builder.Connect(controller.get_wheel_velocities_output_port(),
                    plant.get_wheel_velocities_input_port())


def _loop_periods(*, plant, sonar, planner, controller) -> dict:
    """The period of each of the four systems that states one."""
    periods = {}
    for name, read in (
            ("planner.dt", lambda: planner.params.dt),
            ("sonar.period", lambda: sonar.sonar.period),
            ("controller.period", lambda: controller.period),
            ("plant.period", lambda: plant.period)):
        try:
            periods[name] = float(read())
        except AttributeError:  # a user's system: nothing to compare
            pass
    return periods


def build_diagram(scenario: Scenario, start_index: int = 0, *,
                  log: bool = True):
    """The closed loop of the paper for one start of ``scenario``.

    Subsystems are named ``plant``, ``sonar``, ``planner``, ``controller``
    and ``goal`` (a constant source feeding the planner's ``goal`` port);
    with ``log`` also ``pose_log``, ``mode_log``, ``ranges_log`` and
    ``wheel_log`` (VectorLogSinks sampled every planner period). The
    diagram exports the ``pose``, ``mode``, ``ranges``, ``reference`` and
    ``wheel_velocities`` signals as output ports of the same names.

    When ``scenario.noise`` turns it on, ``odometry`` (an
    :class:`OdometryDrift`) stands between the plant's pose and the planner
    and controller, and ``range_noise`` (a :class:`NoisyRanges`) between
    the sonar and the planner. ``pose`` and ``ranges`` (exported and
    logged) stay the true ones: collisions are judged on the true pose.
    """
    if not 0 <= start_index < len(scenario.starts):
        raise IndexError(
            f"start_index {start_index} is out of range: scenario "
            f"{scenario.name!r} has {len(scenario.starts)} start(s)")
    builder = DiagramBuilder()
    plant = builder.AddNamedSystem("plant", DifferentialDrivePlant(
        robot=scenario.robot, period=scenario.planner.dt,
        initial_pose=scenario.starts[start_index]))
    sonar = builder.AddNamedSystem("sonar", SonarRing(
        obstacles=scenario.obstacles, sonar=scenario.sonar))
    planner = builder.AddNamedSystem("planner", make_planner(
        scenario.planner_kind, params=scenario.planner, sonar=scenario.sonar))
    controller = builder.AddNamedSystem("controller", PIController(
        controller=scenario.controller, robot=scenario.robot,
        planner=scenario.planner))
    goal = builder.AddNamedSystem(
        "goal", ConstantVectorSource(list(scenario.goal)))

    pose = plant.get_pose_output_port()
    # With noise on, the planner and the controller see the odometry's pose
    # and the noisy ranges; the sonar and the logs see the true pose.
    estimate, ranges = pose, sonar.get_ranges_output_port()
    noise = scenario.noise
    if noise.odometry_enabled:
        odometry = builder.AddNamedSystem("odometry", OdometryDrift(
            noise=noise, half_axle=scenario.robot.half_axle,
            period=scenario.planner.dt))
        builder.Connect(pose, odometry.get_input_port())
        estimate = odometry.get_output_port()
    if noise.ranges_enabled:
        range_noise = builder.AddNamedSystem("range_noise", NoisyRanges(
            noise=noise, max_range=scenario.sonar.max_range,
            count=len(scenario.sonar.angles_deg),
            period=scenario.sonar.period))
        builder.Connect(ranges, range_noise.get_input_port())
        ranges = range_noise.get_output_port()
    connect_loop(builder, plant=plant, sonar=sonar, planner=planner,
                 controller=controller, estimate=estimate, ranges=ranges)
    builder.Connect(goal.get_output_port(), planner.get_goal_input_port())

    builder.ExportOutput(pose, "pose")
    builder.ExportOutput(planner.get_mode_output_port(), "mode")
    builder.ExportOutput(sonar.get_ranges_output_port(), "ranges")
    builder.ExportOutput(planner.get_reference_output_port(), "reference")
    builder.ExportOutput(plant.get_applied_wheel_velocities_output_port(),
                         "wheel_velocities")
    if log:
        period = scenario.planner.dt
        for name, port in (
                ("pose_log", pose),
                ("mode_log", planner.get_mode_output_port()),
                ("ranges_log", sonar.get_ranges_output_port()),
                ("wheel_log",
                 plant.get_applied_wheel_velocities_output_port())):
            LogVectorOutput(port, builder, publish_period=period).set_name(
                name)
    diagram = builder.Build()
    diagram.set_name(scenario.name or "adaptive_path_planning")
    return diagram
