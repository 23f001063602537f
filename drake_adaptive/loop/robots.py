"""Adds one complete robot (plant, sonar, planner, controller, and on
request noise and loggers) to a caller's DiagramBuilder, so that any number
of them can share one diagram. :func:`build_diagram` is this plus a name.

This is the one place where a robot is wired: ``build_diagram`` (one robot,
its sub-Diagram named ``robot``) and multi-robot diagrams (one sub-Diagram
per robot, named for it) both call :func:`add_adaptive_robot`. The robot is the kinematic
:class:`DifferentialDrivePlant`, or one that lives in a caller's
MultibodyPlant (``plant=``, see :mod:`drake_adaptive.loop.multibody_robot`).
"""

import dataclasses
import typing

from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from drake_adaptive.systems.controller import PIController
from drake_adaptive.systems.controller import ControllerTunables
from drake_adaptive.systems.goal import GoalInput, RobotGoal
from drake_adaptive.systems.multibody_drive import WheelTunables
from drake_adaptive.systems.noise import (
    NoiseParams, NoisyRanges, OdometryDrift, OdometryTunables,
    RangeNoiseTunables)
from drake_adaptive.geometry.obstacles import Obstacle, check_obstacles
from drake_adaptive.loop.multibody_robot import (
    add_multibody_drive, connect_multibody_drive, excluded_geometry_ids,
    read_wheel_base, robot_params_for, start_transform)
from drake_adaptive.params import (
    EXTENDED_A_MAX, MULTIBODY_PATH_ERROR, POSITIVE, ControllerParams,
    PlannerParams, RobotParams, SonarParams, WheelDriveParams,
    argument_error, at_rate, check_bool, check_instance, check_vector,
    error_line, is_real, is_sequence, number_problem, raise_problems,
    rate_problems)
from drake_adaptive.planners import make_planner
from drake_adaptive.planners._base import PlannerTunables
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
    """The DifferentialDrivePlant, or the caller's MultibodyPlant. The
    systems (plant, sonar, planner, controller, body) are those inside the
    robot's sub-Diagram; the ports below are the sub-Diagram's (evaluate
    them in ``diagram.GetMyContextFromRoot(root_context)``)."""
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
    """OutputPort: the true sonar ranges (m), before any noise."""
    wheel_velocities: object
    """OutputPort: the applied [v_r, v_l] (m/s)."""
    goal: typing.Optional[object]
    """InputPort: the goal [u_o, v_o] (m) of the planner, for the caller to
    connect (the robot's sub-Diagram's ``goal`` input, into a
    :class:`GoalInput` that refuses it unconnected or not finite); None
    when a fixed ``goal`` was given (then a :class:`RobotGoal` holds it as
    a parameter: :meth:`set_goal`)."""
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
    diagram: object = None
    """The robot's sub-Diagram (named ``name``, or ``robot`` for
    ``name=""``): its systems, one box in your diagram, whose exported
    ports are the fields above; None for a robot you assembled."""
    goal_source: object = None
    """The :class:`RobotGoal` (its parameter) or :class:`GoalInput` (its
    input, checked) that feeds the planner's goal, else None (a robot you
    assembled)."""
    build: typing.Optional["_Build"] = None
    """What :func:`add_adaptive_robot` was given and read (for
    :meth:`set_params`); None for a robot you assembled."""

    @property
    def start(self):
        """The start [u, v, θ] the robot was built with (None for a robot
        you assembled)."""
        return None if self.build is None else list(self.build.start)

    def set_start(self, context, pose) -> None:
        """Sets the start [u, v, θ] (m, m, rad) in ``context``, a context
        of the diagram that holds the robot (a fresh one: the other
        systems' state is not reset): the kinematic plant's state, or
        the chassis' free-body pose in the MultibodyPlant's context (its
        height, roll and pitch the model's default) and the pose system's
        last θ. A run from it is the run of a robot built with that
        ``start``."""
        build = self._built("set_start")
        pose = _checked_start(self.name, pose, argument="set_start: pose")
        plant_context = self._context_of("set_start", self.plant, context)
        if build.wheel_base is None:
            self.plant.set_pose(plant_context, pose)
            return
        self.plant.SetFreeBodyPose(
            plant_context, build.wheel_base.chassis,
            start_transform(self.plant, build.wheel_base, pose))
        self.planar_pose.set_theta(self._context_of(
            "set_start", self.planar_pose, context), pose[2])

    def set_goal(self, context, goal) -> None:
        """Sets the goal [u_o, v_o] (m) in ``context`` (a context of the
        diagram that holds the robot), for a robot built with a ``goal``
        (one built with ``goal=None`` reads its goal input).
        ``ValueError`` naming the robot and the value unless two finite
        numbers."""
        self._built("set_goal")
        self.goal_source.set_goal(self._context_of(
            "set_goal", self.goal_source, context), goal)

    def set_params(self, context, *, planner: PlannerParams = None,
                   sonar: SonarParams = None,
                   controller: ControllerParams = None,
                   robot: RobotParams = None) -> None:
        """Sets the robot's tunables in ``context`` (a context of the
        diagram that holds it) to those of a robot built with these
        arguments: what is not given is what :func:`add_adaptive_robot`
        was given, and the same values are derived from them (the sonar
        and controller periods, the model's r and b, ``robot_for`` and
        ``controller_planner``). Each group is checked as the systems'
        constructors check it (their ``ValueError`` naming the field),
        and nothing is set unless all pass. What fixes a system's shape
        cannot change in a context: ``planner.dt`` (every period) and the
        sonar count."""
        build = self._built("set_params")
        self._context_of("set_params", self.planner, context)
        check_param_types("set_params", robot=robot, sonar=sonar,
                          planner=planner, controller=controller)
        given = dict(build.given)
        given.update({k: v for k, v in (
            ("planner", planner), ("sonar", sonar),
            ("controller", controller), ("robot", robot)) if v is not None})
        built = self.planner_params.dt
        if given["planner"] is not None and given["planner"].dt != built:
            raise ValueError(
                f"set_params: planner.dt is the loop's period, fixed when "
                f"robot {self.name!r} was built ({built:g} s); build another "
                f"for {given['planner'].dt!r} s")
        changes = [(system, value) for system, value in
                   build.tunables(**given) if system is not None]
        for system, value in changes:
            system.check_tunables(value)
        for system, value in changes:
            system.set_tunables(system.GetMyMutableContextFromRoot(context),
                                value)

    def tunables(self, context) -> PlannerTunables:
        """The planner's parameters, sonar and robot (as the loop derived
        it) that ``context`` holds: what :meth:`set_params` set, else the
        build's (the judge reads the body radius here)."""
        return self.planner.get_tunables(
            self._context_of("tunables", self.planner, context))

    def _context_of(self, what: str, system, root):
        """``system``'s context in ``root``, the root context of the
        diagram that holds this robot: ``TypeError`` for anything but a
        Context (None reached Drake as a null pointer, which ends the
        program), ``ValueError`` for another diagram's or a subsystem's."""
        from pydrake.systems.framework import Context_
        if not isinstance(root, Context_[float]):
            raise argument_error(what, "context", "the root Context of the "
                                 f"diagram that holds robot {self.name!r}",
                                 root)
        try:
            return system.GetMyMutableContextFromRoot(root)
        except RuntimeError as e:
            raise ValueError(f"{what}: context must be the root context of "
                             f"the diagram that holds robot {self.name!r} "
                             f"({error_line(e)})") from None

    def _built(self, what: str):
        if self.build is None:
            raise ValueError(f"{what}: robot {self.name!r} was assembled by "
                             "hand; set its systems' parameters and state "
                             "in their contexts")
        return self.build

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
              planner: PlannerParams, *, physics: bool = False
              ) -> RobotParams:
    """``robot`` as the loop builds it for planner ``kind``.

    **Choice.** ``extended`` with its ``speed_rule`` brakes by a
    deceleration, so its robot has wheels with an acceleration bound: one
    whose ``a_max`` is left at 0 gets ``EXTENDED_A_MAX`` (1 m/s²); a
    given a_max is kept. Every other planner (and extended without the
    rule) drives the robot as given, so the paper's runs are unchanged.

    A MultibodyPlant robot gets the same: its wheels have no ramp, and
    the planner's a_max is its model of the robot's braking. The shipped
    robot keeps within it (its tyres skid it to a stop from 0.4 m/s in
    0.018 m, some 4.5 m/s², after the period's hold the rule counts as
    its latency, against the 0.08 m planned at 1 m/s²:
    ``tests/test_multibody_robot.py``); other decelerations and latencies
    handed to the planner moved its near-touches from one paper run to
    another instead of removing them (docs/multibody.md).

    What the physics adds is the path: a MultibodyPlant robot
    (``physics``) whose ``path_error`` is left at 0 gets
    ``MULTIBODY_PATH_ERROR``, the distance its tyres' slip carried the
    shipped robot from where its wheel commands take it; a given
    path_error is kept, and the kinematic plant (which drives its
    commands exactly) keeps 0."""
    if kind == "extended" and planner.speed_rule:
        if robot.a_max == 0.0:
            robot = dataclasses.replace(robot, a_max=EXTENDED_A_MAX)
        if physics and robot.path_error == 0.0:
            robot = dataclasses.replace(
                robot, path_error=MULTIBODY_PATH_ERROR)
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
    check_param_types(owner, robot=robot, sonar=sonar, planner=planner,
                      controller=controller, noise=noise, drive=drive)
    if noise is not None:
        # Checked here, not only where a noise system is built: a NaN or
        # negative sigma reads as "no noise" and would pass unseen.
        raise_problems(noise.problems(), owner)
    check_instance(owner, "name", more.get("name", ""), str, "a str",
                   optional=False)
    if "start" in more:
        check_vector(owner, "start", more["start"], 3,
                     "[u, v, theta] (3 finite numbers: m, m, rad)")
    goal = more.get("goal")
    if goal is not None:
        # Its type and length here; that it is finite, where the goal is
        # kept (RobotGoal, naming the robot, as set_goal does).
        expected = "[u_o, v_o] (2 finite numbers of metres) or None"
        if not is_sequence(goal) or not all(is_real(x) for x in goal):
            raise argument_error(owner, "goal", expected, goal)
        if len(goal) != 2:
            raise argument_error(owner, "goal", expected, goal, ValueError)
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
    for switch in ("hold", "default_pose"):
        if switch in more:
            check_bool(owner, switch, more[switch])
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


_PARAM_TYPES = {"robot": RobotParams, "sonar": SonarParams,
                "planner": PlannerParams, "controller": ControllerParams,
                "noise": NoiseParams, "drive": WheelDriveParams}


def check_param_types(what: str = "add_adaptive_robot", **groups) -> None:
    """``TypeError`` naming the first parameter group that is neither
    None nor of its dataclass."""
    for argument, value in groups.items():
        kind = _PARAM_TYPES[argument]
        check_instance(what, argument, value, kind, f"a {kind.__name__}")


@dataclasses.dataclass
class _Tuning:
    """The parameters each system of a robot is built with, derived from
    what :func:`add_adaptive_robot` (or :meth:`AdaptiveRobot.set_params`)
    was given."""

    planner: PlannerParams
    sonar: SonarParams
    controller: ControllerParams
    robot: RobotParams
    controller_planner: PlannerParams


def _derive(kind: str, *, planner, sonar, controller, robot,
            wheel_base=None) -> _Tuning:
    """The one place the loop's parameters are derived from the given
    ones: sonar and controller left to their defaults run at planner.dt;
    a MultibodyPlant robot takes the model's r, b and body radius (and a
    sonar not given sits on that disc); ``robot_for`` and
    ``controller_planner`` for the planner ``kind``."""
    planner = planner or PlannerParams()
    sonar_given = sonar is not None
    sonar, controller = at_rate(planner.dt, sonar=sonar,
                                controller=controller)
    if wheel_base is None:
        robot = robot_for(kind, robot or RobotParams(), planner)
    else:
        robot = robot_for(kind, robot_params_for(wheel_base, robot), planner,
                          physics=True)
        robot.validate()
        if not sonar_given:
            # The sonars sit on the body disc read from the model.
            sonar = dataclasses.replace(sonar,
                                        mount_radius=robot.body_radius)
    return _Tuning(planner=planner, sonar=sonar, controller=controller,
                   robot=robot, controller_planner=controller_planner(
                       kind, planner, robot=robot, sonar=sonar))


@dataclasses.dataclass
class _Build:
    """What :func:`add_adaptive_robot` was given and built, for
    :meth:`AdaptiveRobot.set_params` to derive a context's parameters as
    a build derives them."""

    kind: str
    start: tuple
    given: dict
    """planner, sonar, controller and robot as given (None: default)."""
    noise: NoiseParams
    wheel_base: object = None
    systems: dict = dataclasses.field(default_factory=dict)
    """The robot's tunable systems by role: plant (kinematic), sonar,
    planner, controller, drive, odometry, range_noise."""

    def tunables(self, **given) -> list:
        """(system, abstract parameter) of each tunable system, for a robot
        built with ``given``."""
        t = _derive(self.kind, wheel_base=self.wheel_base, **given)
        base = self.wheel_base
        # In the order a build constructs them, so that the first
        # refusal is the one a build would raise.
        values = {
            "plant": t.robot,
            "drive": None if base is None else WheelTunables(
                wheel_radius=base.wheel_radius, v_max=t.robot.v_max,
                signs=tuple(base.signs)),
            "sonar": t.sonar,
            "planner": PlannerTunables(params=t.planner, sonar=t.sonar,
                                       robot=t.robot),
            "controller": ControllerTunables(
                controller=t.controller, robot=t.robot,
                planner=t.controller_planner),
            "odometry": OdometryTunables(noise=self.noise,
                                         half_axle=t.robot.half_axle),
            "range_noise": RangeNoiseTunables(noise=self.noise,
                                              max_range=t.sonar.max_range)}
        return [(self.systems.get(role), value)
                for role, value in values.items()]


def _checked_start(name: str, pose, argument: str = "start") -> list:
    """``pose`` as [u, v, θ] floats; ``TypeError`` or ``ValueError``
    naming ``argument`` and the robot."""
    if hasattr(pose, "tolist"):  # a NumPy array
        pose = pose.tolist()
    return check_vector(f"robot {name!r}" if name else "the robot",
                        argument, pose, 3,
                        "[u, v, theta] (3 finite numbers: m, m, rad)")


def add_adaptive_robot(
        builder: DiagramBuilder, *, name: str, start, goal=None,
        scene_graph=None, obstacles: typing.Sequence[Obstacle] = (),
        robot: RobotParams = None, sonar: SonarParams = None,
        planner: PlannerParams = None, controller: ControllerParams = None,
        noise: NoiseParams = None, log: bool = False,
        color=(0.2, 0.4, 0.8, 1.0), kind: str = "paper", plant=None,
        model_instance=None, chassis: str = None, wheel_joints=None,
        wheel_radius: float = None, drive: WheelDriveParams = None,
        default_pose: bool = False, sonar_height: float = None,
        hold: bool = True) -> AdaptiveRobot:
    """Adds a robot that starts at ``start`` [u, v, θ] and plans towards
    ``goal`` [u_o, v_o] (or towards whatever the caller connects to the
    returned ``goal`` input, when ``goal`` is None).

    Its systems are one sub-Diagram named ``name`` (``robot`` for
    ``name=""``, as :func:`build_diagram` has it; ``AdaptiveRobot.
    diagram``), so that your graph shows one box per robot: inside,
    ``plant`` (the kinematic robot: it is the library's, part of the
    robot), ``sonar``, ``planner``, ``controller`` and ``goal`` (and
    ``body``, ``odometry``, ``range_noise``, ``planar_pose`` and ``drive``
    when present). Its ports: inputs ``goal`` (with ``goal=None``),
    ``query_object`` (a SceneGraph sonar), ``body_poses`` and
    ``plant_state`` (a MultibodyPlant robot); outputs ``pose``, ``mode``,
    ``reference``, ``ranges``, ``wheel_velocities``, ``goal`` (what the
    planner reads), ``geometry_pose`` (a kinematic body in a SceneGraph)
    and ``desired_state`` (to a MultibodyPlant), all wired here. The
    loggers (``<name>_pose_log`` ..., or ``pose_log`` ...) sit beside it.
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
    the model. A :class:`PlanarBodyPose` (``planar_pose``) feeds the
    pose from the chassis; a :class:`WheelSpeedDrive` (``drive``) holds
    the wheel speeds over each planner period and drives the wheel
    actuators' PD velocity loops. **Nothing changes ``plant`` unless
    asked**: the actuators' gains are set only with ``drive`` (a
    WheelDriveParams; without it each wheel actuator must have a velocity
    gain in the model, else ``ValueError`` naming it), and the chassis'
    default pose is set to ``start`` only with ``default_pose=True``;
    otherwise the start goes in the context
    (:meth:`AdaptiveRobot.set_start`, which :func:`simulate_robots` calls
    for each robot on the context it makes). The robot's own geometry and the floor are excluded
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
        wheel_radius=wheel_radius, sonar_height=sonar_height, hold=hold,
        default_pose=default_pose)
    if (scene_graph is None or obstacles) and sonar_height is not None:
        raise ValueError("add_adaptive_robot: sonar_height is for the "
                         "SceneGraph sonar (give scene_graph= and no "
                         "obstacles); the analytic SonarRing is planar")
    if plant is None and not hold:
        raise ValueError("add_adaptive_robot: hold=False is for a "
                         "MultibodyPlant robot (plant=); the kinematic "
                         "plant samples its command once per period")
    # Checked above: any sequence of numbers (a NumPy array too) as floats.
    start = [float(x) for x in start]
    goal = None if goal is None else [float(x) for x in goal]
    # Every name the robot takes in ``builder`` (its box and its loggers;
    # its systems are named inside the box): Drake would stop the
    # interpreter at Build() (SystemExit) on a second system of one name.
    box = name or "robot"
    parts = [box] + ([_prefixed(name, log_name) for log_name in LOG_NAMES]
                     if log else [])
    taken = [part for part in parts if builder.HasSubsystemNamed(part)]
    if taken:
        raise ValueError(
            f"name {name!r}: this builder already has a system named "
            f"{taken[0]!r} (another robot of that name); give the robot a "
            "unique name")
    given = dict(planner=planner, sonar=sonar, controller=controller,
                 robot=robot)
    noise = noise or NoiseParams()
    # The robot's systems go in a sub-Diagram of their own, named for the
    # robot: one box in the caller's graph, whose ports are the robot's.
    inner = DiagramBuilder()
    body = None
    pose_system = wheel_drive = base = None
    own = ()
    if plant is None:
        # One rate: sonar and controller left to their defaults run at
        # planner.dt; given ones must already (connect_loop checks).
        tuning = _derive(kind, **given)
        planner, sonar, controller, robot = (
            tuning.planner, tuning.sonar, tuning.controller, tuning.robot)
        # Choice: the kinematic plant is the library's, a part of the
        # robot: inside its box (a MultibodyPlant stays the caller's).
        driven = plant = inner.AddNamedSystem("plant", DifferentialDrivePlant(
            robot=robot, period=planner.dt, initial_pose=start))
        wheels = plant.get_applied_wheel_velocities_output_port()
        if scene_graph is not None:
            body = inner.AddNamedSystem("body", RobotBodyGeometry(
                scene_graph, name=box, robot=robot, color=color))
            inner.Connect(plant.get_pose_output_port(),
                          body.get_pose_input_port())
            inner.ExportOutput(body.get_geometry_pose_output_port(),
                               "geometry_pose")
            own = tuple(body.body_geometry_ids())
    else:
        base = read_wheel_base(
            plant, scene_graph=scene_graph, model_instance=model_instance,
            chassis=chassis, wheel_joints=wheel_joints,
            wheel_radius=wheel_radius)
        model_instance = base.chassis.model_instance()
        check_not_driven(builder, plant, model_instance, name)
        tuning = _derive(kind, wheel_base=base, **given)
        planner, sonar, controller, robot = (
            tuning.planner, tuning.sonar, tuning.controller, tuning.robot)
        pose_system, wheel_drive = add_multibody_drive(
            inner, plant=plant, base=base, model_instance=model_instance,
            start=start, robot=robot, period=planner.dt, drive=drive,
            default_pose=default_pose, hold=hold)
        driven = _DrivenThrough(pose_system, wheel_drive)
        wheels = wheel_drive.get_applied_wheel_velocities_output_port()
        own = tuple(excluded_geometry_ids(plant, scene_graph,
                                          model_instance))
    sensed = scene_graph is not None and not obstacles
    if sensed:
        ring = inner.AddNamedSystem("sonar", SceneGraphSonarRing(
            sonar=sonar, excluded_geometries=own, height=(
                SONAR_HEIGHT if sonar_height is None else sonar_height)))
        inner.ExportInput(ring.get_query_object_input_port(), "query_object")
    else:
        ring = inner.AddNamedSystem("sonar", SonarRing(
            obstacles=obstacles, sonar=sonar))
    brain = inner.AddNamedSystem("planner", _make_planner(
        kind=kind, planner=planner, sonar=sonar, robot=robot))
    pi = inner.AddNamedSystem("controller", PIController(
        controller=controller, robot=robot,
        planner=tuning.controller_planner))
    # The goal passes through a named system, so that it can be logged
    # (the judge reads it at every sample: a goal may move), and refused
    # when missing or not finite.
    source = inner.AddNamedSystem("goal", GoalInput(robot=name) if goal is None
                                  else RobotGoal(robot=name, goal=goal))
    if goal is None:
        inner.ExportInput(source.get_goal_input_port(), "goal")
    inner.Connect(source.get_goal_output_port(), brain.get_goal_input_port())
    build = _Build(kind=kind, start=tuple(_checked_start(name, start)),
                   given=given, noise=noise, wheel_base=base,
                   systems={"sonar": ring, "planner": brain,
                            "controller": pi, "drive": wheel_drive})
    if base is None:
        build.systems["plant"] = plant

    pose = driven.get_pose_output_port()
    true_ranges = ring.get_ranges_output_port()
    # With noise on, the planner and the controller see the odometry's pose
    # and the noisy ranges; the sonar and the logs see the true pose.
    estimate, ranges = pose, true_ranges
    if noise.odometry_enabled:
        odometry = inner.AddNamedSystem("odometry", OdometryDrift(
            noise=noise, half_axle=robot.half_axle, period=planner.dt))
        inner.Connect(pose, odometry.get_input_port())
        estimate = odometry.get_output_port()
        build.systems["odometry"] = odometry
    if noise.ranges_enabled:
        range_noise = inner.AddNamedSystem("range_noise", NoisyRanges(
            noise=noise, max_range=sonar.max_range,
            count=len(sonar.angles_deg), period=sonar.period))
        inner.Connect(ranges, range_noise.get_input_port())
        ranges = range_noise.get_output_port()
        build.systems["range_noise"] = range_noise
    connect_loop(inner, plant=driven, sonar=ring, planner=brain,
                 controller=pi, estimate=estimate, ranges=ranges)
    for port, exported in (
            (pose, "pose"), (brain.get_mode_output_port(), "mode"),
            (brain.get_reference_output_port(), "reference"),
            (true_ranges, "ranges"), (wheels, "wheel_velocities"),
            (source.get_goal_output_port(), "goal")):
        inner.ExportOutput(port, exported)
    stack = inner.Build()
    stack.set_name(box)
    builder.AddSystem(stack)
    if base is not None:
        connect_multibody_drive(builder, plant=plant,
                                model_instance=model_instance,
                                robot_diagram=stack)
    if body is not None:
        builder.Connect(stack.GetOutputPort("geometry_pose"),
                        scene_graph.get_source_pose_port(body.source_id()))
    if sensed:
        builder.Connect(scene_graph.get_query_output_port(),
                        stack.GetInputPort("query_object"))

    result = AdaptiveRobot(
        name=name, plant=plant, sonar=ring, planner=brain, controller=pi,
        body=body, pose=stack.GetOutputPort("pose"),
        mode=stack.GetOutputPort("mode"),
        reference=stack.GetOutputPort("reference"),
        ranges=stack.GetOutputPort("ranges"),
        wheel_velocities=stack.GetOutputPort("wheel_velocities"),
        goal=stack.GetInputPort("goal") if goal is None else None,
        robot_params=robot, planner_params=planner, scene_graph=scene_graph,
        obstacles=tuple(obstacles) if isinstance(ring, SonarRing) else (),
        own_geometries=own, model_instance=model_instance,
        planar_pose=pose_system, drive=wheel_drive,
        goal_signal=stack.GetOutputPort("goal"), goal_source=source,
        build=build, diagram=stack)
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
