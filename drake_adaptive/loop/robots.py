"""Adds one complete robot (plant, sonar, planner, controller, and on
request noise and loggers) to a caller's DiagramBuilder, so that any number
of them can share one diagram. :func:`build_diagram` is this plus a name.

This is the one place where a robot is wired: ``build_diagram`` (one robot,
bare subsystem names) and multi-robot diagrams (``<name>_`` prefixes) both
call :func:`add_adaptive_robot`. The robot is the kinematic
:class:`DifferentialDrivePlant`, or one that lives in a caller's
MultibodyPlant (``plant=``, see :mod:`drake_adaptive.loop.multibody_robot`).
"""

import dataclasses
import typing

from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    ConstantVectorSource, LogVectorOutput, PassThrough)

from drake_adaptive.systems.controller import PIController
from drake_adaptive.systems.noise import NoiseParams, NoisyRanges, OdometryDrift
from drake_adaptive.geometry.obstacles import Obstacle, check_obstacles
from drake_adaptive.loop.multibody_robot import (
    add_multibody_drive, excluded_geometry_ids, read_wheel_base,
    robot_params_for)
from drake_adaptive.params import (
    EXTENDED_A_MAX, POSITIVE, ControllerParams, PlannerParams, RobotParams,
    SonarParams, WheelDriveParams, argument_error, at_rate, check_bool,
    check_instance, check_vector, is_sequence, number_problem,
    raise_problems, rate_problems)
from drake_adaptive.planners import make_planner
from drake_adaptive.planners.extended import rotation_speed
from drake_adaptive.planners.paper import AdaptivePathPlanner
from drake_adaptive.systems.plant import DifferentialDrivePlant
from drake_adaptive.systems.robot_geometry import RobotBodyGeometry
from drake_adaptive.systems.scenegraph_sonar import (
    SONAR_HEIGHT, SceneGraphSonarRing)
from drake_adaptive.systems.sonar import SonarRing

LOG_NAMES = ("pose_log", "mode_log", "ranges_log", "wheel_log", "goal_log")
"""The VectorLogSinks a robot added with ``log=True`` gets (each prefixed
``<name>_`` when the robot has a name)."""


@dataclasses.dataclass
class AdaptiveRobot:
    """The systems and ports of one robot added by
    :func:`add_adaptive_robot`. Output ports belong to the subsystems, so
    the caller connects or logs them in the same builder."""

    name: str
    plant: object
    """The DifferentialDrivePlant, or the caller's MultibodyPlant."""
    sonar: typing.Union[SonarRing, SceneGraphSonarRing]
    planner: AdaptivePathPlanner
    controller: PIController
    body: typing.Optional[RobotBodyGeometry]
    """The kinematic body registered with SceneGraph (a RobotBodyGeometry);
    None without a ``scene_graph`` and for a MultibodyPlant robot."""

    pose: object
    """OutputPort: the true [u, v, θ] (m, m, rad) of the plant."""
    mode: object
    """OutputPort: the planner's :class:`Mode` as a number."""
    reference: object
    """OutputPort: the planner's [u_d, v_d] (m)."""
    ranges: object
    """OutputPort: the eight true sonar ranges (m), before any noise."""
    wheel_velocities: object
    """OutputPort: the applied [v_r, v_l] (m/s)."""
    goal: typing.Optional[object]
    """InputPort: the goal [u_o, v_o] (m) of the planner, for the caller to
    connect (the input of a PassThrough named ``<name>_goal`` that feeds
    the planner's ``goal``); None when a fixed ``goal`` was given (then it
    is fed by a ConstantVectorSource named ``<name>_goal``)."""
    robot_params: RobotParams = None
    planner_params: PlannerParams = None
    """The parameters the robot was built with (the judge's default
    criteria read the body radius here)."""
    scene_graph: object = None
    """The SceneGraph the body was registered with, or None."""
    obstacles: tuple = ()
    """The obstacles of the analytic sonar (empty with ``scene_graph``)."""
    logs: typing.Optional[dict] = None
    """With ``log=True``: ``{"pose_log": sink, "mode_log": ..., "ranges_log":
    ..., "wheel_log": ..., "goal_log": ...}`` (VectorLogSinks sampled
    every planner period, the true pose and ranges); None otherwise.
    :func:`simulate_robots` needs them (:meth:`add_logs` adds them to a
    robot you assembled)."""
    own_geometries: tuple = ()
    """GeometryIds that are this robot, or that it stands on: its sonar
    does not sense them and :func:`simulate_robots` does not judge them as
    obstacles (the kinematic body; a MultibodyPlant robot's model instance
    and the floor, see ``excluded_geometry_ids``)."""
    model_instance: object = None
    """A MultibodyPlant robot's ModelInstanceIndex, else None."""
    planar_pose: object = None
    """A MultibodyPlant robot's :class:`PlanarBodyPose`, else None."""
    drive: object = None
    """A MultibodyPlant robot's :class:`WheelSpeedDrive`, else None."""
    goal_signal: object = None
    """OutputPort: the goal [u_o, v_o] (m) the planner reads (logged as
    ``goal_log``)."""

    def add_logs(self, builder) -> dict:
        """Adds the five VectorLogSinks :func:`simulate_robots` reads (true
        pose, mode, true ranges, applied wheel speeds and goal, sampled
        every planner period, named ``<name>_pose_log`` ...) to
        ``builder``, sets :attr:`logs` and returns it. For a robot
        assembled from your own systems (give it ``goal_signal``);
        ``add_adaptive_robot(..., log=True)`` calls it."""
        if self.goal_signal is None:
            raise ValueError("goal_signal: give the OutputPort that feeds "
                             "the planner's goal input; the judge logs it")
        period = (self.planner_params or PlannerParams()).dt
        self.logs = {}
        for log_name, port in zip(LOG_NAMES, (
                self.pose, self.mode, self.ranges, self.wheel_velocities,
                self.goal_signal)):
            sink = LogVectorOutput(port, builder, publish_period=period)
            sink.set_name(_prefixed(self.name, log_name))
            self.logs[log_name] = sink
        return self.logs


def _prefixed(name: str, part: str) -> str:
    return f"{name}_{part}" if name else part


def _make_planner(*, kind: str, planner: PlannerParams, sonar: SonarParams,
                  robot: RobotParams):
    """The one place a robot's planner is constructed: by name, from the
    registry (``drake_adaptive.planners``)."""
    return make_planner(kind, params=planner, sonar=sonar, robot=robot)


def robot_for(kind: str, robot: RobotParams,
              planner: PlannerParams) -> RobotParams:
    """``robot`` as the loop builds it for planner ``kind``.

    **Choice.** ``extended`` with its ``speed_rule`` brakes by a
    deceleration, so its robot has wheels with an acceleration bound: one
    whose ``a_max`` is left at 0 gets ``EXTENDED_A_MAX`` (1 m/s²); a
    given a_max is kept. Every other planner (and extended without the
    rule) drives the robot as given, so the paper's runs are unchanged."""
    if kind == "extended" and planner.speed_rule and robot.a_max == 0.0:
        return dataclasses.replace(robot, a_max=EXTENDED_A_MAX)
    return robot


def controller_planner(kind: str, planner: PlannerParams, *,
                       robot: RobotParams, sonar: SonarParams
                       ) -> PlannerParams:
    """``planner`` as the controller of a ``kind`` robot reads it (the
    controller takes its self-rotation speed v_c from it).

    **Choice.** ``extended`` with its ``speed_rule`` turns on the spot at
    the speed its robot allows (:func:`~drake_adaptive.planners.extended.
    rotation_speed`: stop within half a cone of where the turn ends), not
    at the paper's v_c; every other planner keeps ``planner.v_c``, so the
    paper's runs are unchanged. ``robot`` is the robot as
    :func:`robot_for` builds it (its a_max is the brake)."""
    if kind == "extended" and planner.speed_rule:
        return dataclasses.replace(planner, v_c=rotation_speed(
            robot=robot, sonar=sonar, dt=planner.dt,
            brake=robot.a_max or EXTENDED_A_MAX))
    return planner


def connect_loop(builder, *, plant, sonar, planner, controller,
                 estimate=None, ranges=None, command=None) -> None:
    """Wires the paper's closed loop among four systems already added to
    ``builder``: the plant's pose feeds the sonar; ``estimate`` (default:
    the plant's pose) feeds the planner and the controller; ``ranges``
    (default: the sonar's) feeds the planner; the planner's reference and
    mode feed the controller, whose wheel speeds go to ``command``
    (default: the plant's wheel input; give another input port to put a
    hold, a motor model or a probe between them, and connect its output to
    the plant yourself). The planner's ``goal`` input is left to the
    caller. The four must run at one rate (``ValueError`` naming the
    periods that differ)."""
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
                    command or plant.get_wheel_velocities_input_port())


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


def check_robot_arguments(*, builder, scene_graph, obstacles, robot,
                          sonar, planner, controller, noise, plant=None,
                          drive=None, **more) -> tuple:
    """Raises ``TypeError`` (a wrong type) or ``ValueError`` (a wrong
    value) naming the first argument of :func:`add_adaptive_robot` that is
    wrong (a wrong type used to surface as an ``AttributeError`` about an
    internal name, or as Drake's "incompatible constructor arguments").
    ``more`` are the other arguments by name (start, goal, log, kind, ...),
    checked when given. Returns ``obstacles`` as a tuple."""
    from pydrake.geometry import SceneGraph
    from pydrake.multibody.plant import MultibodyPlant
    from pydrake.multibody.tree import ModelInstanceIndex

    owner = "add_adaptive_robot"
    check_instance(owner, "builder", builder, DiagramBuilder,
                   "a pydrake DiagramBuilder", optional=False)
    check_instance(owner, "scene_graph", scene_graph, SceneGraph,
                   "a pydrake SceneGraph")
    check_instance(owner, "plant", plant, MultibodyPlant,
                   "a pydrake MultibodyPlant")
    obstacles = check_obstacles(owner, obstacles)
    for argument, value, kind in (
            ("robot", robot, RobotParams), ("sonar", sonar, SonarParams),
            ("planner", planner, PlannerParams),
            ("controller", controller, ControllerParams),
            ("noise", noise, NoiseParams),
            ("drive", drive, WheelDriveParams)):
        check_instance(owner, argument, value, kind, f"a {kind.__name__}")
    check_instance(owner, "name", more.get("name", ""), str, "a str",
                   optional=False)
    if "start" in more:
        check_vector(owner, "start", more["start"], 3,
                     "[u, v, theta] (3 finite numbers: m, m, rad)")
    if more.get("goal") is not None:
        check_vector(owner, "goal", more["goal"], 2,
                     "[u_o, v_o] (2 finite numbers of metres) or None")
    if "log" in more:
        check_bool(owner, "log", more["log"])
    if "kind" in more:
        check_instance(owner, "kind", more["kind"], str, "a planner name "
                       "(a str, one of planner_names())", optional=False)
    if "color" in more:
        check_vector(owner, "color", more["color"], 4,
                     "[r, g, b, a] (4 finite numbers)")
    check_instance(owner, "chassis", more.get("chassis"), str,
                   "a body name (a str)")
    joints = more.get("wheel_joints")
    if joints is not None and not (
            is_sequence(joints) and len(joints) == 2
            and all(isinstance(j, str) for j in joints)):
        raise argument_error(owner, "wheel_joints", "two joint names "
                             "(right, left), each a str, or None", joints)
    check_instance(owner, "model_instance", more.get("model_instance"),
                   ModelInstanceIndex, "a ModelInstanceIndex")
    if "hold" in more:
        check_bool(owner, "hold", more["hold"])
    if more.get("sonar_height") is not None:
        problem = number_problem(more["sonar_height"], POSITIVE)
        if problem:
            raise ValueError(f"{owner}: sonar_height {problem}")
    if more.get("wheel_radius") is not None:
        problem = number_problem(more["wheel_radius"], POSITIVE)
        if problem:
            raise ValueError(f"{owner}: wheel_radius {problem}")
    for argument in ("chassis", "wheel_joints", "model_instance",
                     "wheel_radius", "drive"):
        if plant is None and more.get(argument, drive if argument ==
                                      "drive" else None) is not None:
            raise ValueError(f"{owner}: {argument} is for a MultibodyPlant "
                             "robot: give plant= too (or leave it None)")
    return obstacles


def check_not_driven(builder, plant, model_instance, name: str) -> None:
    """Refuses (``ValueError``) a second robot on a model instance whose
    ``desired_state`` input another robot already drives: Drake would end
    the interpreter (``SystemExit``) on the second connection."""
    port = plant.get_desired_state_input_port(model_instance)
    if builder.IsConnectedOrExported(port):
        raise ValueError(
            f"add_adaptive_robot: model_instance "
            f"{plant.GetModelInstanceName(model_instance)!r} is already "
            f"driven (its desired_state input is connected): robot "
            f"{name!r} needs a model instance of its own (add the model "
            "again under another name and give model_instance=)")


def add_adaptive_robot(
        builder: DiagramBuilder, *, name: str, start, goal=None,
        scene_graph=None, obstacles: typing.Sequence[Obstacle] = (),
        robot: RobotParams = None, sonar: SonarParams = None,
        planner: PlannerParams = None, controller: ControllerParams = None,
        noise: NoiseParams = None, log: bool = False,
        color=(0.2, 0.4, 0.8, 1.0), kind: str = "paper", plant=None,
        model_instance=None, chassis: str = None, wheel_joints=None,
        wheel_radius: float = None, drive: WheelDriveParams = None,
        sonar_height: float = None, hold: bool = True) -> AdaptiveRobot:
    """Adds a robot that starts at ``start`` [u, v, θ] and plans towards
    ``goal`` [u_o, v_o] (or towards whatever the caller connects to the
    returned ``goal`` input, when ``goal`` is None).

    Its subsystems are named ``<name>_plant``, ``<name>_sonar``,
    ``<name>_planner`` and ``<name>_controller`` (and ``<name>_body``,
    ``<name>_goal``, ``<name>_odometry``, ``<name>_range_noise`` and the
    loggers ``<name>_pose_log`` ... when present); with ``name=""`` the
    bare names (``plant``, ``sonar``, ...) that :func:`build_diagram` uses.
    The plant's pose feeds the sonar, planner and controller; the sonar's
    ranges feed the planner; the planner's reference and mode feed the
    controller, whose wheel speeds drive the plant. All run at
    ``planner.dt``: a ``sonar`` or ``controller`` not given gets that
    period, and given ones must have it (``ValueError`` naming the field
    otherwise).

    With ``scene_graph`` the robot's body is registered there (as the
    source ``name``, so names must be unique) and the sonar is a
    :class:`SceneGraphSonarRing` that senses every proximity geometry
    except this body — the world and every other robot. Without it the
    sonar is a :class:`SonarRing` over ``obstacles``, which sees no other
    robot.

    When ``noise`` turns it on, an :class:`OdometryDrift` stands between
    the plant's pose and the planner and controller, and a
    :class:`NoisyRanges` between the sonar and the planner. The returned
    ``pose`` and ``ranges`` (and the logs) stay the true ones.

    With ``log`` five VectorLogSinks sample the true pose, the mode, the
    true ranges, the applied wheel speeds and the goal every planner
    period (see ``AdaptiveRobot.logs``); :func:`simulate_robots` judges
    from them.

    With ``plant`` (a finalized, discrete MultibodyPlant holding the robot)
    no kinematic plant is added: the loop closes through ``plant``. The
    robot is read from it (:func:`read_wheel_base`): the free body
    ``chassis`` (default ``"chassis"``), the revolute ``wheel_joints``
    (right, left; default ``("right_wheel_joint", "left_wheel_joint")``),
    each with an actuator, looked up in ``model_instance`` (default: the
    chassis'); P is the joints' midpoint, b half their distance, r
    ``wheel_radius`` or the wheel's collision cylinder's. ``robot`` may be
    None (the model's r and b, the default body radius) or must agree with
    the model. A :class:`PlanarBodyPose` (``<name>_planar_pose``) feeds the
    pose from the chassis; a :class:`WheelSpeedDrive` (``<name>_drive``)
    holds the wheel speeds over each planner period and drives the wheel
    actuators' PD velocity loops (``drive``); the chassis' default pose is
    set to ``start``. The robot's own geometry and the floor are excluded
    from its SceneGraph sonar and from the judge
    (``AdaptiveRobot.own_geometries``). ``obstacles`` given with a
    ``scene_graph`` (either robot) make the sonar the analytic
    :class:`SonarRing` over them, the SceneGraph serving only to show and
    to hold the robot.

    ``sonar_height`` (m above the floor, default ``SONAR_HEIGHT``) is the
    height of the :class:`SceneGraphSonarRing`'s rays; it is refused when
    the sonar is the analytic :class:`SonarRing` (planar: it has none).
    ``hold`` (default True) holds each wheel command of a MultibodyPlant
    robot over the planner's period (:class:`WheelSpeedDrive`'s hold);
    False hands the controller's output to the wheels at every plant step
    (the controller then re-steers at the plant's rate towards a reference
    meant for the whole period: see the hold's note there). The kinematic
    plant samples its command once per period by construction: ``hold``
    must stay True for it.

    The body disc of a MultibodyPlant robot is read from its chassis'
    collision geometry (``robot_params_for``: its planar bounding radius
    about P); a given ``robot.body_radius`` smaller than that is refused,
    and with ``sonar`` None the sonars sit on that disc too.
    """
    # The obstacles come back a tuple: a generator is read once.
    obstacles = check_robot_arguments(
        builder=builder, scene_graph=scene_graph, obstacles=obstacles,
        robot=robot, sonar=sonar, planner=planner, controller=controller,
        noise=noise, plant=plant, drive=drive, name=name, start=start,
        goal=goal, log=log, kind=kind, color=color, chassis=chassis,
        wheel_joints=wheel_joints, model_instance=model_instance,
        wheel_radius=wheel_radius, sonar_height=sonar_height, hold=hold)
    if (scene_graph is None or obstacles) and sonar_height is not None:
        raise ValueError("add_adaptive_robot: sonar_height is for the "
                         "SceneGraph sonar (give scene_graph= and no "
                         "obstacles); the analytic SonarRing is planar")
    if plant is None and not hold:
        raise ValueError("add_adaptive_robot: hold=False is for a "
                         "MultibodyPlant robot (plant=); the kinematic "
                         "plant samples its command once per period")
    sonar_given = sonar is not None
    # Checked above: any sequence of numbers (a NumPy array too) as floats.
    start = [float(x) for x in start]
    goal = None if goal is None else [float(x) for x in goal]
    # Every name the robot will add: Drake would stop the interpreter at
    # Build() (SystemExit) on a second system of one name.
    parts = ["planner", "sonar", "controller", "goal"] + (
        ["plant"] + (["body"] if scene_graph is not None else [])
        if plant is None else ["planar_pose", "drive"])
    if noise is not None:
        parts += (["odometry"] if noise.odometry_enabled else []) + (
            ["range_noise"] if noise.ranges_enabled else [])
    parts += list(LOG_NAMES) if log else []
    taken = [part for part in parts
             if builder.HasSubsystemNamed(_prefixed(name, part))]
    if taken:
        raise ValueError(
            f"name {name!r}: this builder already has a system named "
            f"{_prefixed(name, taken[0])!r} (another robot of that name, "
            "or a MultibodyPlant named 'plant'); give the robot a unique "
            "name")
    planner = planner or PlannerParams()
    # One rate: sonar and controller left to their defaults run at
    # planner.dt; given ones must already (connect_loop checks).
    sonar, controller = at_rate(planner.dt, sonar=sonar,
                                controller=controller)
    noise = noise or NoiseParams()
    body = None
    pose_system = wheel_drive = None
    own = ()
    if plant is None:
        robot = robot_for(kind, robot or RobotParams(), planner)
        driven = plant = builder.AddNamedSystem(
            _prefixed(name, "plant"), DifferentialDrivePlant(
                robot=robot, period=planner.dt, initial_pose=start))
        wheels = plant.get_applied_wheel_velocities_output_port()
        if scene_graph is not None:
            source = name or "robot"
            body = builder.AddNamedSystem(_prefixed(name, "body"),
                                          RobotBodyGeometry(
                scene_graph, name=source, robot=robot, color=color))
            builder.Connect(plant.get_pose_output_port(),
                            body.get_pose_input_port())
            builder.Connect(body.get_geometry_pose_output_port(),
                            scene_graph.get_source_pose_port(
                                body.source_id()))
            own = tuple(body.body_geometry_ids())
    else:
        base = read_wheel_base(
            plant, scene_graph=scene_graph, model_instance=model_instance,
            chassis=chassis, wheel_joints=wheel_joints,
            wheel_radius=wheel_radius)
        model_instance = base.chassis.model_instance()
        check_not_driven(builder, plant, model_instance, name)
        robot = robot_for(kind, robot_params_for(base, robot), planner)
        robot.validate()
        if not sonar_given:
            sonar = dataclasses.replace(sonar,
                                        mount_radius=robot.body_radius)
        pose_system, wheel_drive = add_multibody_drive(
            builder, plant=plant, base=base, model_instance=model_instance,
            start=start, robot=robot, period=planner.dt, drive=drive,
            hold=hold,
            names=(_prefixed(name, "planar_pose"), _prefixed(name, "drive")))
        driven = _DrivenThrough(pose_system, wheel_drive)
        wheels = wheel_drive.get_applied_wheel_velocities_output_port()
        own = tuple(excluded_geometry_ids(plant, scene_graph,
                                          model_instance))
    if scene_graph is None or obstacles:
        ring = builder.AddNamedSystem(_prefixed(name, "sonar"), SonarRing(
            obstacles=obstacles, sonar=sonar))
    else:
        ring = builder.AddNamedSystem(_prefixed(name, "sonar"),
                                      SceneGraphSonarRing(
            sonar=sonar, excluded_geometries=own, height=(
                SONAR_HEIGHT if sonar_height is None else sonar_height)))
        builder.Connect(scene_graph.get_query_output_port(),
                        ring.get_query_object_input_port())
    brain = builder.AddNamedSystem(_prefixed(name, "planner"),
                                   _make_planner(kind=kind, planner=planner,
                                                sonar=sonar, robot=robot))
    pi = builder.AddNamedSystem(_prefixed(name, "controller"), PIController(
        controller=controller, robot=robot, planner=controller_planner(
            kind, planner, robot=robot, sonar=sonar)))
    # The goal passes through a named system, so that it can be logged
    # (the judge reads it at every sample: a goal may move).
    if goal is not None:
        source = builder.AddNamedSystem(
            _prefixed(name, "goal"), ConstantVectorSource(list(goal)))
        goal_input = None
    else:
        source = builder.AddNamedSystem(_prefixed(name, "goal"),
                                        PassThrough(2))
        goal_input = source.get_input_port()
    goal_output = source.get_output_port()
    builder.Connect(goal_output, brain.get_goal_input_port())

    pose = driven.get_pose_output_port()
    true_ranges = ring.get_ranges_output_port()
    # With noise on, the planner and the controller see the odometry's pose
    # and the noisy ranges; the sonar and the logs see the true pose.
    estimate, ranges = pose, true_ranges
    if noise.odometry_enabled:
        odometry = builder.AddNamedSystem(
            _prefixed(name, "odometry"), OdometryDrift(
                noise=noise, half_axle=robot.half_axle, period=planner.dt))
        builder.Connect(pose, odometry.get_input_port())
        estimate = odometry.get_output_port()
    if noise.ranges_enabled:
        range_noise = builder.AddNamedSystem(
            _prefixed(name, "range_noise"), NoisyRanges(
                noise=noise, max_range=sonar.max_range,
                count=len(sonar.angles_deg), period=sonar.period))
        builder.Connect(ranges, range_noise.get_input_port())
        ranges = range_noise.get_output_port()
    connect_loop(builder, plant=driven, sonar=ring, planner=brain,
                 controller=pi, estimate=estimate, ranges=ranges)

    result = AdaptiveRobot(
        name=name, plant=plant, sonar=ring, planner=brain, controller=pi,
        body=body, pose=pose, mode=brain.get_mode_output_port(),
        reference=brain.get_reference_output_port(), ranges=true_ranges,
        wheel_velocities=wheels, goal=goal_input, robot_params=robot,
        planner_params=planner, scene_graph=scene_graph,
        obstacles=tuple(obstacles) if isinstance(ring, SonarRing) else (),
        own_geometries=own, model_instance=model_instance,
        planar_pose=pose_system, drive=wheel_drive, goal_signal=goal_output)
    if log:
        result.add_logs(builder)
    return result


class _DrivenThrough:
    """A MultibodyPlant robot's two ends as :func:`connect_loop` sees a
    plant: the pose out of :class:`PlanarBodyPose`, the wheel speeds into
    :class:`WheelSpeedDrive`."""

    def __init__(self, pose_system, drive):
        self._pose, self._drive = pose_system, drive

    def get_pose_output_port(self):
        return self._pose.get_pose_output_port()

    def get_wheel_velocities_input_port(self):
        return self._drive.get_wheel_velocities_input_port()
