"""Paper worlds (and any user's) as static geometry in a MultibodyPlant.

A scenario's planar obstacles become prisms standing on the floor z = 0,
``height`` tall, welded to the world body with collision (proximity) and
visual (illustration) roles:

- a ``!Box``, or a ``!Polygon`` that is a rectangle, is a ``Box``;
- a ``!Circle`` is a ``Cylinder``;
- a convex ``!Polygon`` is a ``Convex`` prism, from an OBJ made in memory;
- a non-convex ``!Polygon`` is cut into convex pieces (ear clipping, then
  merging neighbours while the union stays convex), one ``Convex`` each.

The same worlds can be written as SDFormat (:func:`write_sdf`, convex pieces
as OBJ files beside the ``.sdf``) and read back (:func:`add_sdf_world`).
Nothing here registers a floor for proximity: the sonar's rays run
parallel to it and would only slow the sphere tracing down.
"""

import dataclasses
import importlib.resources
import logging
import math
import os
import typing

import numpy as np
from pydrake.common import MemoryFile
from pydrake.geometry import (
    Box as BoxShape, Convex, Cylinder, HalfSpace, InMemoryMesh, Shape)
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import (
    AddMultibodyPlantSceneGraph, CoulombFriction, MultibodyPlant)

from drake_adaptive.geometry.obstacles import (  # noqa: F401 -- re-exported
    OBSTACLE_HEIGHT, Box, Circle, Obstacle, Polygon, check_obstacles, cross,
    signed_area, triangulate)
from drake_adaptive.params import (
    NON_NEGATIVE, POSITIVE, check_bool, check_instance, check_name,
    check_number, error_line, is_sequence)
from drake_adaptive.worlds.scenario import Scenario


def _check_plant(owner: str, plant) -> None:
    check_instance(owner, "plant", plant, MultibodyPlant,
                   "a pydrake MultibodyPlant", optional=False)

OBSTACLE_COLOR = (0.55, 0.45, 0.35, 1.0)
"""RGBA of the obstacles in visualizers."""


@dataclasses.dataclass
class Piece:
    """One convex solid of an obstacle: a Drake shape, its pose in the
    world, and (for a ``Convex``) the OBJ text it was made from."""

    shape: Shape
    pose: RigidTransform
    obj: str = ""


def _is_convex(points: np.ndarray, eps: float = 1e-12) -> bool:
    """For a counterclockwise polygon: no clockwise turn at any vertex."""
    n = len(points)
    return all(cross(points[k - 1], points[k], points[(k + 1) % n]) >= -eps
               for k in range(n))


def _rectangle(points: np.ndarray):
    """(center, size, angle) if the counterclockwise ``points`` are a
    rectangle, else None."""
    if len(points) != 4:
        return None
    edges = np.roll(points, -1, axis=0) - points
    lengths = np.hypot(edges[:, 0], edges[:, 1])
    for k in range(4):
        a, b = edges[k], edges[(k + 1) % 4]
        if abs(float(np.dot(a, b))) > 1e-9 * lengths[k] * lengths[
                (k + 1) % 4]:
            return None
    return (points.mean(axis=0), (lengths[0], lengths[1]),
            math.atan2(edges[0, 1], edges[0, 0]))


def _merge(a: list[int], b: list[int]):
    """The union of two counterclockwise index cycles that share exactly one
    edge, or None."""
    for k in range(len(a)):
        i, j = a[k], a[(k + 1) % len(a)]
        if j in b and b[(b.index(j) + 1) % len(b)] == i:
            # a runs i -> j; b runs j -> i. Splice b's path between them.
            start = b.index(i)
            path = [b[(start + m) % len(b)] for m in range(1, len(b) - 1)]
            return a[:k + 1] + path + a[k + 1:]
    return None


def convex_pieces(vertices) -> list[np.ndarray]:
    """A simple polygon as convex polygons (counterclockwise vertex
    arrays) whose union it is: itself when convex, otherwise its
    triangles merged greedily while each union stays convex."""
    points = np.asarray(vertices, dtype=float)
    if signed_area(points) < 0.0:
        points = points[::-1]
    if _is_convex(points):
        return [points]
    pieces = triangulate(points)
    merged = True
    while merged:
        merged = False
        for p in range(len(pieces)):
            for q in range(p + 1, len(pieces)):
                union = _merge(pieces[p], pieces[q])
                if union is not None and _is_convex(points[union]):
                    pieces[p] = union
                    pieces.pop(q)
                    merged = True
                    break
            if merged:
                break
    return [points[piece] for piece in pieces]


def prism_obj(points: np.ndarray, height: float) -> str:
    """OBJ text of the prism over the counterclockwise polygon ``points``
    from z = 0 to ``height``, outward-facing."""
    n = len(points)
    lines = [f"v {x:.9g} {y:.9g} {z:.9g}" for z in (0.0, height)
             for x, y in points]
    lines.append("f " + " ".join(str(k + 1) for k in reversed(range(n))))
    lines.append("f " + " ".join(str(n + k + 1) for k in range(n)))
    for k in range(n):
        m = (k + 1) % n
        lines.append(f"f {k + 1} {m + 1} {n + m + 1} {n + k + 1}")
    return "\n".join(lines) + "\n"


def _box_piece(center, size, angle, height) -> Piece:
    return Piece(BoxShape(float(size[0]), float(size[1]), height),
                 RigidTransform(RollPitchYaw(0.0, 0.0, float(angle)),
                                [center[0], center[1], height / 2.0]))


def obstacle_pieces(obstacle: Obstacle, *, height: float = OBSTACLE_HEIGHT,
                    name: str = "obstacle") -> list[Piece]:
    """The convex solids that stand for one planar obstacle."""
    if isinstance(obstacle, Box):
        return [_box_piece(obstacle.center, obstacle.size, obstacle.angle,
                           height)]
    if isinstance(obstacle, Circle):
        return [Piece(Cylinder(float(obstacle.radius), height),
                      RigidTransform([obstacle.center[0], obstacle.center[1],
                                      height / 2.0]))]
    if not isinstance(obstacle, Polygon):
        raise TypeError(f"not an obstacle: {obstacle!r}")
    points = np.asarray(obstacle.vertices, dtype=float)
    if signed_area(points) < 0.0:
        points = points[::-1]
    rectangle = _rectangle(points)
    if rectangle is not None:
        return [_box_piece(*rectangle, height)]
    pieces = []
    for k, convex in enumerate(convex_pieces(points)):
        obj = prism_obj(convex, height)
        mesh = InMemoryMesh(mesh_file=MemoryFile(obj, ".obj", f"{name}_{k}"))
        pieces.append(Piece(Convex(mesh), RigidTransform(), obj))
    return pieces


def add_obstacles(plant: MultibodyPlant, obstacles: typing.Sequence[Obstacle],
                  *, height: float = OBSTACLE_HEIGHT, prefix: str = "obstacle"
                  ) -> list:
    """Welds ``obstacles`` to ``plant``'s world body with collision and
    visual geometry. Call before ``plant.Finalize()``. Returns the
    collision GeometryIds."""
    _check_plant("add_obstacles", plant)
    obstacles = check_obstacles("add_obstacles", obstacles)
    height = check_number("add_obstacles", "height", height, POSITIVE,
                          "of metres")
    check_name("add_obstacles", "prefix", prefix)
    body = plant.world_body()
    friction = CoulombFriction(0.5, 0.5)
    ids = []
    for k, obstacle in enumerate(obstacles):
        for j, piece in enumerate(obstacle_pieces(
                obstacle, height=height, name=f"{prefix}_{k}")):
            name = f"{prefix}_{k}_{j}"
            ids.append(plant.RegisterCollisionGeometry(
                body, piece.pose, piece.shape, name, friction))
            plant.RegisterVisualGeometry(
                body, piece.pose, piece.shape, name + "_visual",
                np.asarray(OBSTACLE_COLOR))
    return ids


def _check_path(owner: str, path) -> None:
    """``TypeError`` naming ``path`` unless it is a str or os.PathLike."""
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"{owner}: path must be a file path (a str or "
                        f"os.PathLike), got {type(path).__name__}")


def _world_plant(owner, builder, *, plant, scene_graph, time_step,
                 finalize):
    """(plant, scene_graph, finalize): the caller's pair, or a new pair
    named ``plant`` and ``scene_graph`` (Drake's names, which
    ``AddDefaultVisualization`` looks for); ``finalize`` None resolved
    (finalize a plant made here, not the caller's)."""
    check_number(owner, "time_step", time_step, NON_NEGATIVE, "of seconds")
    if finalize is not None:
        check_bool(owner, "finalize", finalize)
    finalize = plant is None if finalize is None else finalize
    if (plant is None) != (scene_graph is None):
        raise ValueError("plant, scene_graph: give both (as "
                         "AddMultibodyPlantSceneGraph returns them) or "
                         "neither")
    if plant is not None:
        if plant.is_finalized():
            raise ValueError("plant: already finalized; add the world "
                             "first and call plant.Finalize() after")
        return plant, scene_graph, finalize
    return AddMultibodyPlantSceneGraph(
        builder, time_step=float(time_step)) + (finalize,)


def add_scenario_world(builder, scenario: Scenario, *,
                       height: float = OBSTACLE_HEIGHT, plant=None,
                       scene_graph=None, time_step: float = 0.0,
                       finalize: bool = None):
    """``scenario``'s obstacles welded to the world body of a
    MultibodyPlant in ``builder``. Returns (plant, scene_graph).

    Without ``plant`` a new plant and SceneGraph are added (named ``plant``
    and ``scene_graph``), at ``time_step`` (s; 0: continuous, as nothing
    moves in a bare world) and finalized unless ``finalize=False``. With
    the caller's ``plant`` and ``scene_graph`` (not yet finalized) the
    obstacles go into them, and ``Finalize()`` is left to the caller
    (unless ``finalize=True``): so that a robot can be added to the same
    plant."""
    check_instance("add_scenario_world", "scenario", scenario, Scenario,
                   "a Scenario", optional=False)
    height = check_number("add_scenario_world", "height", height, POSITIVE,
                          "of metres")
    plant, scene_graph, finalize = _world_plant(
        "add_scenario_world", builder, plant=plant, scene_graph=scene_graph,
        time_step=time_step, finalize=finalize)
    add_obstacles(plant, scenario.obstacles, height=height)
    if finalize:
        plant.Finalize()
    return plant, scene_graph


def add_sdf_world(builder, path: typing.Union[str, os.PathLike], *,
                  plant=None, scene_graph=None, time_step: float = 0.0,
                  finalize: bool = None):
    """The models of the SDFormat (or URDF, MJCF) file at ``path`` in a
    MultibodyPlant in ``builder``; their collision geometry is what a
    SceneGraphSonarRing senses. Returns (plant, scene_graph). ``plant``,
    ``scene_graph``, ``time_step`` and ``finalize`` as in
    :func:`add_scenario_world`. (Drake's Parser reads no Gazebo ``.world``
    file: ``worlds/gazebo.py`` reads BARN's.)"""
    _check_path("add_sdf_world", path)
    if not os.path.isfile(path):
        raise ValueError(f"add_sdf_world: path {os.fspath(path)!r}: no such "
                         f"file")
    plant, scene_graph, finalize = _world_plant(
        "add_sdf_world", builder, plant=plant, scene_graph=scene_graph,
        time_step=time_step, finalize=finalize)
    try:
        Parser(plant).AddModels(os.fspath(path))
    except RuntimeError as e:
        # The parser's own account (an unknown suffix, a malformed file),
        # its first line, with the argument named.
        raise ValueError(f"add_sdf_world: path {os.fspath(path)!r}: "
                         f"{error_line(e)}") from None
    if finalize:
        plant.Finalize()
    return plant, scene_graph


FLOOR_NAME = "floor"
"""The name of the floor's collision geometry (:func:`add_floor`); the
sonar and the judge of a MultibodyPlant robot skip it."""

FLOOR_THICKNESS = 1.0
"""Thickness (m) of a box floor (:func:`add_floor` with ``bounds``)."""


def add_floor(plant, *, friction: float = 1.0, bounds=None):
    """Welds the floor z = 0 (collision and visual) to ``plant``'s world
    body, for a MultibodyPlant robot's wheels to roll on. Call before
    ``Finalize()``. Returns its collision GeometryId. The sonar and the
    judge of a MultibodyPlant robot skip it (see
    ``loop/multibody_robot.excluded_geometry_ids``).

    The floor is a ``HalfSpace``, or with ``bounds`` [u0, v0, u1, v1] (m)
    a ``Box`` of :data:`FLOOR_THICKNESS` whose top face z = 0 covers them.

    **Choice (the box floor).** Drake 1.51 crashes (a segmentation fault
    in the proximity engine's copy, at the first Context) when a
    ``HalfSpace`` shares the world body with some hundred other anchored
    geometries (measured: a BARN world's 209 cylinders, and 100 of them,
    crash; 50 do not). A box has a finite bounding box and does not; on
    it the wheels roll on a flat top face as on the half space."""
    _check_plant("add_floor", plant)
    # Zero friction is no floor for wheels: they would spin in place.
    friction = check_number("add_floor", "friction", friction, POSITIVE)
    if bounds is not None and not (
            is_sequence(bounds) and len(bounds) == 4):
        raise TypeError(f"add_floor: bounds must be [u0, v0, u1, v1] "
                        f"(4 numbers of metres) or None, got {bounds!r}")
    body = plant.world_body()
    if bounds is None:
        # Drake warns, at every context of a plant with a HalfSpace, that
        # deformable bodies cannot touch it. There are none here: the one
        # message is silenced (for good: the contexts come later,
        # anywhere).
        drake_logger = logging.getLogger("drake")
        if not any(isinstance(f, _QuietHalfSpaceWarning)
                   for f in drake_logger.filters):
            drake_logger.addFilter(_QuietHalfSpaceWarning())
        pose, shape = RigidTransform(), HalfSpace()
    else:
        u0, v0, u1, v1 = (check_number("add_floor", f"bounds[{k}]", x,
                                       unit="of metres")
                          for k, x in enumerate(bounds))
        if not (u1 > u0 and v1 > v0):
            raise ValueError(f"bounds: expected [u0, v0, u1, v1] with "
                             f"u1 > u0 and v1 > v0, got {list(bounds)}")
        pose = RigidTransform([0.5 * (u0 + u1), 0.5 * (v0 + v1),
                               -0.5 * FLOOR_THICKNESS])
        shape = BoxShape(u1 - u0, v1 - v0, FLOOR_THICKNESS)
    floor = plant.RegisterCollisionGeometry(
        body, pose, shape, FLOOR_NAME, CoulombFriction(friction, friction))
    plant.RegisterVisualGeometry(body, RigidTransform([0.0, 0.0, -0.005]),
                                 BoxShape(40.0, 40.0, 0.01), "floor_visual",
                                 np.array([0.92, 0.92, 0.9, 1.0]))
    return floor


class _QuietHalfSpaceWarning(logging.Filter):
    """Drops Drake's "half spaces ... deformable contact" warning only."""

    def filter(self, record):
        return "half spaces are not currently supported" not in (
            record.getMessage())


def _data_path(*parts) -> str:
    return os.fspath(importlib.resources.files("drake_adaptive").joinpath(
        *parts))


def robot_model_path() -> str:
    """The shipped SDFormat differential-drive robot
    (``drake_adaptive/models/diff_drive_robot.sdf``): chassis at the axle
    midpoint, revolute ``right_wheel_joint``/``left_wheel_joint`` with
    actuators, r = 0.0925 m, b = 0.167 m, two casters, body radius 0.2 m
    (eq. (13)'s robot)."""
    return _data_path("models", "diff_drive_robot.sdf")


SDF_WORLDS = ("fig10_mixed_shapes",)
"""The SDFormat worlds shipped with the package (written by
:func:`write_sdf` from the paper scenarios of the same names)."""


def sdf_world_path(name: str = "fig10_mixed_shapes") -> str:
    """The path of the shipped SDFormat world ``name`` (see
    :data:`SDF_WORLDS`), for :func:`add_sdf_world`."""
    check_instance("sdf_world_path", "name", name, str, "a str",
                   optional=False)
    if name not in SDF_WORLDS:
        raise ValueError(f"name: unknown SDF world {name!r}; shipped: "
                         f"{', '.join(SDF_WORLDS)}")
    return _data_path("worlds", "sdf", f"{name}.sdf")


def add_robot_model(plant, *, name: str = "robot"):
    """Adds the shipped robot (:func:`robot_model_path`) to ``plant`` as a
    model instance named ``name``; returns its ModelInstanceIndex. Call
    before ``Finalize()``."""
    _check_plant("add_robot_model", plant)
    # "" keeps the model file's name (the parser's, renamed if taken).
    check_instance("add_robot_model", "name", name, str, "a str",
                   optional=False)
    parser = Parser(plant)
    parser.SetAutoRenaming(True)
    (instance,) = parser.AddModels(robot_model_path())
    if name:
        plant.RenameModelInstance(instance, name)
    return instance


def write_sdf(obstacles: typing.Sequence[Obstacle],
              path: typing.Union[str, os.PathLike], *,
              model_name: str = "obstacles",
              height: float = OBSTACLE_HEIGHT) -> str:
    """Writes ``obstacles`` as one static SDFormat model; convex pieces go to
    ``<stem>_<k>_<j>.obj`` beside it. Returns the path written."""
    obstacles = check_obstacles("write_sdf", obstacles)
    check_name("write_sdf", "model_name", model_name)
    height = check_number("write_sdf", "height", height, POSITIVE,
                          "of metres")
    _check_path("write_sdf", path)
    path = os.fspath(path)
    folder, stem = os.path.dirname(path), os.path.splitext(
        os.path.basename(path))[0]
    color = " ".join(f"{c:g}" for c in OBSTACLE_COLOR)
    links = []
    for k, obstacle in enumerate(obstacles):
        for j, piece in enumerate(obstacle_pieces(obstacle, height=height)):
            name = f"{model_name}_{k}_{j}"
            if piece.obj:
                mesh_file = f"{stem}_{k}_{j}.obj"
                with open(os.path.join(folder, mesh_file), "w") as f:
                    f.write(piece.obj)
                geometry = (f"<mesh><uri>{mesh_file}</uri>"
                            "<drake:declare_convex/></mesh>")
            elif isinstance(piece.shape, BoxShape):
                s = piece.shape
                geometry = (f"<box><size>{s.width():.9g} {s.depth():.9g} "
                            f"{s.height():.9g}</size></box>")
            else:
                s = piece.shape
                geometry = (f"<cylinder><radius>{s.radius():.9g}</radius>"
                            f"<length>{s.length():.9g}</length></cylinder>")
            xyz = piece.pose.translation()
            yaw = RollPitchYaw(piece.pose.rotation()).yaw_angle()
            pose = f"{xyz[0]:.9g} {xyz[1]:.9g} {xyz[2]:.9g} 0 0 {yaw:.9g}"
            links.append(f"""    <link name="{name}">
      <pose>{pose}</pose>
      <collision name="collision"><geometry>{geometry}</geometry></collision>
      <visual name="visual"><geometry>{geometry}</geometry>
        <material><diffuse>{color}</diffuse></material></visual>
    </link>""")
    text = f"""<?xml version="1.0"?>
<!-- Written by drake_adaptive.worlds.multibody.write_sdf. -->
<sdf version="1.9" xmlns:drake="http://drake.mit.edu">
  <model name="{model_name}">
    <static>true</static>
{chr(10).join(links)}
  </model>
</sdf>
"""
    with open(path, "w") as f:
        f.write(text)
    return path
