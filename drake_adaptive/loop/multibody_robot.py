"""A differential-drive robot that lives in a MultibodyPlant, read from
the plant: its chassis and wheel joints, the paper's point P and heading,
the wheel radius r and half-axle b, the sign that drives each wheel
forward, and the geometry its sonar and judge must not count. Then the
two systems that close the paper's loop through the plant
(:class:`PlanarBodyPose`, :class:`WheelSpeedDrive`), wired to it.

Used by :func:`~drake_adaptive.loop.robots.add_adaptive_robot` with
``plant=``.
"""

import dataclasses
import math
import typing

import numpy as np
from pydrake.geometry import (
    Box, Capsule, Convex, Cylinder, Ellipsoid, HalfSpace, Mesh, Sphere)
from pydrake.math import RigidTransform, RollPitchYaw

from drake_adaptive.params import (
    RobotParams, WheelDriveParams, error_line)
from drake_adaptive.systems.multibody_drive import WheelSpeedDrive
from drake_adaptive.systems.multibody_pose import PlanarBodyPose

DEFAULT_JOINTS = ("right_wheel_joint", "left_wheel_joint")
"""The wheel joints' names looked for when none are given (the shipped
model's, ``drake_adaptive/models/diff_drive_robot.sdf``)."""
DEFAULT_CHASSIS = "chassis"


@dataclasses.dataclass
class WheelBase:
    """What the model says of its differential drive, in the chassis
    frame C, at the plant's default positions."""

    chassis: object
    """The chassis Body (a floating base body)."""
    right_joint: object
    left_joint: object
    offset: tuple
    """P = the midpoint of the two wheel joints, [x, y] in C (m)."""
    heading_offset: float
    """Angle (rad) from C's x axis to the forward direction, the axle
    (right to left wheel) turned by −90°."""
    half_axle: float
    """b (m): half the distance between the wheel joints, in the floor
    plane."""
    wheel_radius: float
    """r (m): given, or the radius of the wheel's collision cylinder or
    sphere."""
    signs: tuple
    """+1 or −1 per wheel: the sign of the joint rate that drives the
    robot forward (from the joint axis)."""
    body_radius: typing.Optional[float] = None
    """The chassis' planar bounding radius about P (m): the largest floor
    distance from P of any point of the chassis body's collision geometry
    (:func:`chassis_radius`); None without a SceneGraph or without
    collision geometry on the chassis."""


def _named(plant, kind, name, model_instance):
    getter = plant.GetBodyByName if kind == "body" else plant.GetJointByName
    try:
        if model_instance is None:
            return getter(name)
        return getter(name, model_instance)
    except RuntimeError as e:
        raise ValueError(f"plant: no {kind} named {name!r}"
                         + ("" if model_instance is None else
                            " in the robot's model instance")
                         + f" ({error_line(e)})") from None


def _wheel_radius(plant, scene_graph, body) -> typing.Optional[float]:
    """The radius of ``body``'s one round collision shape, else None."""
    if scene_graph is None:
        return None
    inspector = scene_graph.model_inspector()
    radii = {round(shape.radius(), 12) for shape in (
        inspector.GetShape(g) for g in plant.GetCollisionGeometriesForBody(
            body)) if isinstance(shape, (Cylinder, Sphere))}
    return radii.pop() if len(radii) == 1 else None


def _shape_points(shape, X_CG: RigidTransform):
    """(points, margin): points of ``shape`` in the chassis frame C whose
    planar distance from P, plus ``margin``, bounds the shape's: a box's
    or a convex hull's vertices (margin 0), a sphere's or capsule's
    centres (margin: the radius), a cylinder's two cap circles (sampled
    finely, exact when upright), an ellipsoid's surface (sampled)."""
    if isinstance(shape, Sphere):
        return [X_CG.translation()], shape.radius()
    if isinstance(shape, Capsule):
        half = shape.length() / 2.0
        return [X_CG.multiply([0.0, 0.0, z]) for z in (-half, half)], (
            shape.radius())
    if isinstance(shape, Box):
        half = np.array([shape.width(), shape.depth(), shape.height()]) / 2
        return [X_CG.multiply(half * np.array([a, b, c]))
                for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)], 0.0
    if isinstance(shape, Cylinder):
        axis = X_CG.rotation().matrix()[:, 2]
        half, r = shape.length() / 2.0, shape.radius()
        if abs(axis[2]) > 1.0 - 1e-12:  # upright: the caps are discs
            return [X_CG.translation()], r
        t = np.linspace(0.0, 2.0 * math.pi, 721)[:-1]
        circle = np.stack([r * np.cos(t), r * np.sin(t)], axis=1)
        return [X_CG.multiply([x, y, z]) for z in (-half, half)
                for x, y in circle], 0.0
    if isinstance(shape, Ellipsoid):
        t, p = np.meshgrid(np.linspace(0.0, 2 * math.pi, 181),
                           np.linspace(0.0, math.pi, 91))
        local = np.stack([shape.a() * np.cos(t) * np.sin(p),
                          shape.b() * np.sin(t) * np.sin(p),
                          shape.c() * np.cos(p)], axis=-1).reshape(-1, 3)
        return [X_CG.multiply(q) for q in local], 0.0
    if isinstance(shape, (Convex, Mesh)):
        hull = shape.GetConvexHull()
        return [X_CG.multiply(hull.vertex(k))
                for k in range(hull.num_vertices())], 0.0
    return None, None


def chassis_radius(plant, scene_graph, body, offset) -> typing.Optional[
        float]:
    """The planar bounding radius (m) about P = ``offset`` [x, y] (in the
    chassis frame) of ``body``'s collision geometry: the largest distance,
    in the chassis' floor plane, from P to a point of it. None without a
    ``scene_graph`` or without collision geometry; ``ValueError`` for a
    shape it cannot bound (a half space)."""
    if scene_graph is None:
        return None
    inspector = scene_graph.model_inspector()
    reach = None
    for g in plant.GetCollisionGeometriesForBody(body):
        shape = inspector.GetShape(g)
        points, margin = _shape_points(shape, inspector.GetPoseInFrame(g))
        if points is None:
            raise ValueError(
                f"plant: the chassis' collision shape "
                f"{inspector.GetName(g)!r} ({type(shape).__name__}) has no "
                "planar bound; give the chassis bounded shapes")
        far = max(math.hypot(q[0] - offset[0], q[1] - offset[1])
                  for q in points) + margin
        reach = far if reach is None else max(reach, far)
    return reach


def read_wheel_base(plant, *, scene_graph=None, model_instance=None,
                    chassis: str = None, wheel_joints=None,
                    wheel_radius: float = None) -> WheelBase:
    """The robot's :class:`WheelBase`, read from a finalized ``plant``
    (``ValueError`` naming what is missing or wrong)."""
    if not plant.is_finalized():
        raise ValueError("plant: call plant.Finalize() before adding the "
                         "robot (its ports exist only then)")
    body = _named(plant, "body", chassis or DEFAULT_CHASSIS, model_instance)
    if not body.is_floating_base_body():
        raise ValueError(f"plant: the chassis {body.name()!r} must be a "
                         "free (floating base) body: the robot drives on "
                         "its wheels' contact with the floor")
    right, left = (_named(plant, "joint", name, model_instance)
                   for name in (wheel_joints or DEFAULT_JOINTS))
    context = plant.CreateDefaultContext()
    frame = body.body_frame()
    points, signs = [], []
    for joint in (right, left):
        if joint.type_name() != "revolute":
            raise ValueError(f"plant: wheel joint {joint.name()!r} is "
                             f"{joint.type_name()}, not revolute")
        X_CJ = plant.CalcRelativeTransform(context, frame,
                                           joint.frame_on_parent())
        points.append(X_CJ.translation())
        signs.append(X_CJ.rotation().multiply(joint.revolute_axis()))
    axle = points[1] - points[0]
    track = math.hypot(axle[0], axle[1])
    if track <= 1e-6:
        raise ValueError("plant: the two wheel joints are at one place")
    forward = np.array([axle[1], -axle[0], 0.0]) / track
    # A wheel spinning at ω about its axis a rolls its centre at
    # ω r (a × z): forward when that points along ``forward``.
    signs = tuple(1.0 if np.dot(np.cross(a, [0.0, 0.0, 1.0]), forward) > 0
                  else -1.0 for a in signs)
    if wheel_radius is None:
        wheel_radius = _wheel_radius(plant, scene_graph, right.child_body())
        if wheel_radius is None:
            raise ValueError("wheel_radius: give it; the right wheel has no "
                             "single collision cylinder or sphere to read "
                             "it from")
    middle = 0.5 * (points[0] + points[1])
    offset = (float(middle[0]), float(middle[1]))
    return WheelBase(chassis=body, right_joint=right, left_joint=left,
                     offset=offset,
                     heading_offset=math.atan2(forward[1], forward[0]),
                     half_axle=0.5 * track, wheel_radius=float(wheel_radius),
                     signs=signs, body_radius=chassis_radius(
                         plant, scene_graph, body, offset))


BODY_RADIUS_TOLERANCE = 1e-6
"""A given ``robot.body_radius`` may be this much (m) below the model's:
rounding in the geometry's poses, never a real part of the chassis."""


def robot_params_for(base: WheelBase, robot: RobotParams = None
                     ) -> RobotParams:
    """``robot`` with the model's r and b (the planner and controller must
    use the model's geometry); a given ``robot`` whose r or b differ from
    the model's by more than 1 mm is refused.

    **Choice (the body disc).** The judged disc, and the ring the sonars
    sit on when the sonar's mount radius is not given, is the chassis'
    planar bounding radius about P (``base.body_radius``): with ``robot``
    None, or a given ``robot`` whose ``body_radius`` is the default,
    it becomes the model's; a given ``body_radius`` smaller than the
    model's is refused (the judge would let the chassis' corners touch
    unseen), a larger one kept (a margin the caller asks for). The
    wheels are their own bodies and are not counted: the paper's body is
    the chassis, and the shipped robot's tyres stand 4 mm out of its
    0.2 m disc. Without a SceneGraph the model's geometry cannot be read
    and the given (or default) radius stands."""
    model = base.body_radius
    default = RobotParams().body_radius
    if robot is None:
        robot = RobotParams(wheel_radius=base.wheel_radius,
                            half_axle=base.half_axle)
        given = False
    else:
        given = robot.body_radius != default
    if model is not None:
        if given and robot.body_radius < model - BODY_RADIUS_TOLERANCE:
            raise ValueError(
                f"robot.body_radius: {robot.body_radius:g} m is smaller "
                f"than the chassis' collision geometry reaches from P "
                f"({model:.4g} m); give at least that, or leave it out")
        if not given or robot.body_radius < model:
            robot = dataclasses.replace(robot, body_radius=model)
    for name, model in (("wheel_radius", base.wheel_radius),
                        ("half_axle", base.half_axle)):
        if abs(getattr(robot, name) - model) > 1e-3:
            raise ValueError(
                f"robot.{name}: {getattr(robot, name):g} m, but the "
                f"model's is {model:.4g} m; leave robot=None or match it")
    return dataclasses.replace(robot, wheel_radius=base.wheel_radius,
                               half_axle=base.half_axle)


def excluded_geometry_ids(plant, scene_graph, model_instance) -> list:
    """What the robot's sonar and its judge do not count as obstacles: the
    collision geometry of every body of its ``model_instance`` (the
    robot's own), and the floor it drives on — every ``HalfSpace``
    registered on the world body, and its geometry named
    ``worlds.multibody.FLOOR_NAME`` (a box floor): the sonar's rays run
    parallel to it (the judge leaves the floor out itself,
    :func:`~drake_adaptive.loop.judge.scene_graph_footprints`)."""
    from drake_adaptive.worlds.multibody import FLOOR_NAME
    ids = [g for b in plant.GetBodyIndices(model_instance)
           for g in plant.GetCollisionGeometriesForBody(plant.get_body(b))]
    if scene_graph is not None:
        inspector = scene_graph.model_inspector()
        ids += [g for g in plant.GetCollisionGeometriesForBody(
            plant.world_body()) if isinstance(inspector.GetShape(g),
                                              HalfSpace)
                or inspector.GetName(g) == FLOOR_NAME]
    return ids


def start_transform(plant, base: WheelBase, start) -> RigidTransform:
    """The chassis pose X_WC that puts P at ``start`` [u, v, θ], with the
    model's default height, roll and pitch."""
    X = plant.GetDefaultFloatingBaseBodyPose(base.chassis)
    rpy = RollPitchYaw(X.rotation())
    yaw = float(start[2]) - base.heading_offset
    c, s = math.cos(yaw), math.sin(yaw)
    x, y = base.offset
    return RigidTransform(
        RollPitchYaw(rpy.roll_angle(), rpy.pitch_angle(), yaw),
        [float(start[0]) - (c * x - s * y), float(start[1]) - (s * x + c * y),
         X.translation()[2]])


def place(plant, base: WheelBase, start) -> None:
    """Sets the chassis' default pose so that P stands at ``start`` [u, v,
    θ] (:func:`start_transform`)."""
    plant.SetDefaultFloatingBaseBodyPose(
        base.chassis, start_transform(plant, base, start))


def add_multibody_drive(builder, *, plant, base: WheelBase, model_instance,
                        start, robot: RobotParams, period: float,
                        drive: WheelDriveParams = None,
                        names=("planar_pose", "drive"),
                        default_pose: bool = False, hold: bool = True,
                        export: bool = True):
    """Adds :class:`PlanarBodyPose` and :class:`WheelSpeedDrive` for the
    robot to ``builder`` (the robot's own), exporting the ports that meet
    ``plant``: inputs ``body_poses`` and ``plant_state``, output
    ``desired_state`` (see :func:`connect_multibody_drive`); with
    ``export`` False they are connected to ``plant`` instead (``builder``
    holds the plant too: one flat diagram). With ``default_pose`` the
    chassis' default pose is set to ``start`` (:func:`place`). Returns
    (pose system, drive system)."""
    if default_pose:
        place(plant, base, start)
    pose = builder.AddNamedSystem(names[0], PlanarBodyPose(
        body_index=base.chassis.index(), offset=base.offset,
        heading_offset=base.heading_offset, period=period,
        initial_theta=float(start[2])))
    wheels = builder.AddNamedSystem(names[1], WheelSpeedDrive(
        plant=plant, model_instance=model_instance,
        right_joint=base.right_joint, left_joint=base.left_joint,
        wheel_radius=base.wheel_radius, v_max=robot.v_max, period=period,
        signs=base.signs, drive=drive, hold=hold))
    if not export:
        builder.Connect(plant.get_body_poses_output_port(),
                        pose.get_body_poses_input_port())
        builder.Connect(plant.get_state_output_port(),
                        wheels.get_state_input_port())
        builder.Connect(wheels.get_desired_state_output_port(),
                        plant.get_desired_state_input_port(model_instance))
        return pose, wheels
    builder.ExportInput(pose.get_body_poses_input_port(), "body_poses")
    builder.ExportInput(wheels.get_state_input_port(), "plant_state")
    builder.ExportOutput(wheels.get_desired_state_output_port(),
                         "desired_state")
    return pose, wheels


def connect_multibody_drive(builder, *, plant, model_instance,
                            robot_diagram) -> None:
    """Wires a robot's sub-Diagram (holding the systems of
    :func:`add_multibody_drive`) to ``plant`` in ``builder``."""
    builder.Connect(plant.get_body_poses_output_port(),
                    robot_diagram.GetInputPort("body_poses"))
    builder.Connect(plant.get_state_output_port(),
                    robot_diagram.GetInputPort("plant_state"))
    builder.Connect(robot_diagram.GetOutputPort("desired_state"),
                    plant.get_desired_state_input_port(model_instance))
