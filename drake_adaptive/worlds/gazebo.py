"""Gazebo SDFormat world files of static models, read as planar obstacles.

Drake's ``Parser`` rejects Gazebo ``.world`` files such as BARN's (their
``<state>`` block and Gazebo-only elements), so this module reads the few
elements a world of static obstacles needs and nothing else:

- ``<world>`` → every ``<model>`` (nested models too), composing poses
  model → link → collision (each ``x y z roll pitch yaw``, roll-pitch-yaw
  as SDFormat defines it: R = Rz(yaw) Ry(pitch) Rx(roll));
- ``<collision><geometry>`` of ``<cylinder>`` → :class:`Circle`, of
  ``<box>`` → :class:`Box` (the footprint of its two horizontal axes).

The planar model has no height: every cylinder and box becomes an infinite
vertical prism, whatever its ``z`` and length. Only yaw shows in the plane,
so a collision whose composed rotation tips its axis off the vertical
(a lying cylinder, a tilted box) is refused rather than flattened wrongly.

Skipped on purpose: ``<plane>`` geometry (ground planes), ``<light>``,
``<state>`` (Gazebo's saved simulation state: it repeats the model poses,
and reading both would double every obstacle), ``<visual>`` (not what the
robot hits) and every element that does not shape a collision (physics,
scene, GUI, …).

Refused, with a one-line ``ValueError`` naming the file and the element:
geometry other than cylinder, box and plane (mesh, sphere, heightmap, …),
non-static models (they may move), ``<include>`` (a model from a database
this reader cannot fetch), ``<actor>``, poses relative to a named frame,
malformed numbers.

Bounds (hostile files): the file is read by :func:`~drake_adaptive.worlds.files.
read_bounded`, at most :data:`MAX_WORLD_BYTES`; a document type declaration
(``<!DOCTYPE``, where entities would expand) is refused before parsing;
models nest at most :data:`MAX_MODEL_DEPTH` deep.
"""

import math
import os
import typing
import xml.etree.ElementTree as ET

import numpy as np

from drake_adaptive.geometry.obstacles import Box, Circle, Obstacle
from drake_adaptive.worlds.files import FileRefused, read_bounded

MAX_WORLD_BYTES = 8 * 1024 * 1024
"""A world file is at most 8 MiB: BARN's largest is 773 KB (world_250).
Parsing costs about 23 bytes of memory per byte of file (a 100 MB world
took 2.3 GB), so the cap keeps a world under 200 MB."""

MAX_MODEL_DEPTH = 16
"""Deepest nesting of ``<model>`` in ``<model>`` (BARN's: 1)."""

_VERTICAL_TOLERANCE = 1e-6
"""|1 - |R_zz|| above which a collision's axis counts as tipped."""


def _fail(path, element: str, what: str) -> typing.NoReturn:
    raise ValueError(f"{path}: <{element}>: {what}")


def _numbers(path, element, text, count: int) -> list[float]:
    parts = (text or "").split()
    try:
        values = [float(x) for x in parts]
    except ValueError:
        _fail(path, element, f"expected {count} numbers, got {text!r}")
    if len(values) != count or not all(math.isfinite(x) for x in values):
        _fail(path, element, f"expected {count} finite numbers, got "
              f"{text!r}")
    return values


def _transform(x, y, z, roll, pitch, yaw) -> np.ndarray:
    """The 4x4 homogeneous transform of an SDFormat pose."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    result = np.eye(4)
    result[:3, :3] = rz @ ry @ rx
    result[:3, 3] = (x, y, z)
    return result


def _pose(path, element: ET.Element, where: str) -> np.ndarray:
    """The pose of ``element`` relative to its parent (identity if none)."""
    pose = element.find("pose")
    if pose is None:
        return np.eye(4)
    # SDFormat 1.6 writes frame='' for "the parent"; 1.7+ uses relative_to.
    for key in ("frame", "relative_to"):
        frame = pose.get(key, "")
        if frame:
            _fail(path, f"{where}/pose",
                  f"{key}={frame!r}: poses relative to a named frame are "
                  "not supported (only relative to the parent)")
    return _transform(*_numbers(path, f"{where}/pose", pose.text, 6))


def _planar(path, transform: np.ndarray, where: str):
    """(u, v, yaw) of a collision frame whose z axis must be vertical."""
    if abs(1.0 - abs(transform[2, 2])) > _VERTICAL_TOLERANCE:
        _fail(path, where, "its axis is tipped off the vertical (roll/pitch "
              "other than 0 or π): a planar world holds only upright "
              "cylinders and boxes")
    yaw = math.atan2(transform[1, 0], transform[0, 0])
    return float(transform[0, 3]), float(transform[1, 3]), yaw


def _collision(path, collision: ET.Element, parent: np.ndarray,
               where: str) -> typing.Optional[Obstacle]:
    where = f"{where}/collision[@name='{collision.get('name', '')}']"
    geometry = collision.find("geometry")
    if geometry is None or len(geometry) == 0:
        _fail(path, where, "has no <geometry>")
    if len(geometry) > 1:
        _fail(path, f"{where}/geometry", "holds more than one shape")
    shape = geometry[0]
    if shape.tag == "plane":
        return None  # the ground
    transform = parent @ _pose(path, collision, where)
    if shape.tag == "cylinder":
        radius = shape.find("radius")
        if radius is None:
            _fail(path, f"{where}/geometry/cylinder", "has no <radius>")
        (r,) = _numbers(path, f"{where}/geometry/cylinder/radius",
                        radius.text, 1)
        if r <= 0.0:
            _fail(path, f"{where}/geometry/cylinder/radius",
                  f"{r:g}: must be positive")
        u, v, _ = _planar(path, transform, where)
        return Circle(center=[u, v], radius=r)
    if shape.tag == "box":
        size = shape.find("size")
        if size is None:
            _fail(path, f"{where}/geometry/box", "has no <size>")
        sx, sy, _ = _numbers(path, f"{where}/geometry/box/size", size.text, 3)
        if sx <= 0.0 or sy <= 0.0:
            _fail(path, f"{where}/geometry/box/size",
                  f"{size.text.strip()!r}: sizes must be positive")
        u, v, yaw = _planar(path, transform, where)
        return Box(center=[u, v], size=[sx, sy], angle=yaw)
    _fail(path, f"{where}/geometry/{shape.tag}",
          "unsupported geometry (only cylinder, box and plane are read)")


def _model(path, model: ET.Element, parent: np.ndarray, where: str,
           out: list, depth: int = 1) -> None:
    if depth > MAX_MODEL_DEPTH:
        _fail(path, "model", f"models nested deeper than {MAX_MODEL_DEPTH}")
    where = f"{where}/model[@name='{model.get('name', '')}']"
    static = model.find("static")
    is_static = static is not None and (static.text or "").strip().lower() in (
        "1", "true")
    transform = parent @ _pose(path, model, where)
    for link in model.findall("link"):
        link_where = f"{where}/link[@name='{link.get('name', '')}']"
        link_transform = transform @ _pose(path, link, link_where)
        for collision in link.findall("collision"):
            obstacle = _collision(path, collision, link_transform,
                                  link_where)
            if obstacle is not None and not is_static:
                _fail(path, where, "is not static (<static>1</static>): a "
                      "model that may move is not a stationary obstacle")
            if obstacle is not None:
                out.append(obstacle)
    for tag in ("include", "actor"):
        if model.find(tag) is not None:
            _fail(path, f"{where}/{tag}", "not supported")
    for nested in model.findall("model"):
        _model(path, nested, transform, where, out, depth + 1)


def read_world(path: typing.Union[str, os.PathLike]) -> list[Obstacle]:
    """The collision geometry of the static models of a Gazebo world file,
    as planar obstacles in the world's x-y plane (u = x, v = y), in file
    order. Raises ``ValueError`` (one line: file, element, what is wrong)
    on anything it cannot read; see the module docstring."""
    path = os.fspath(path)
    try:
        data = read_bounded(path, MAX_WORLD_BYTES, "a world file")
    except FileRefused as e:
        raise ValueError(str(e)) from None
    if b"<!DOCTYPE" in data or b"<!ENTITY" in data:
        raise ValueError(f"{path}: holds a document type declaration "
                         "(<!DOCTYPE or <!ENTITY>); a world file has none")
    try:
        root = ET.fromstring(data)
    except ET.ParseError as e:
        raise ValueError(f"{path}: not well-formed XML: {e}") from None
    if root.tag != "sdf":
        _fail(path, root.tag, "the root element must be <sdf>")
    worlds = root.findall("world")
    if len(worlds) != 1:
        _fail(path, "sdf", f"expected one <world>, found {len(worlds)}")
    world = worlds[0]
    for tag in ("include", "actor"):
        found = world.find(tag)
        if found is not None:
            _fail(path, f"world/{tag}", "not supported (only models "
                  "written out in the file are read)")
    obstacles = []
    for model in world.findall("model"):
        _model(path, model, np.eye(4), "world", obstacles)
    return obstacles
