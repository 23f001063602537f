"""A planar robot's body as SceneGraph geometry, posed from its [u, v, θ]."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import (
    Box, Cylinder, FramePoseVector, GeometryFrame, GeometryInstance,
    MakePhongIllustrationProperties, ProximityProperties)
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.framework import LeafSystem

from drake_adaptive.params import (
    RobotParams, check_instance, check_name, check_vector, checked_params)
from drake_adaptive.systems._ports import port_accessor

BODY_HEIGHT = 0.3
"""Height (m) of the body cylinder, standing on z = 0; it contains the
sonar plane (``scenegraph_sonar.SONAR_HEIGHT``), so robots see each
other."""


class RobotBodyGeometry(LeafSystem):
    """Registers a robot's body with a SceneGraph and poses it.

    .. pydrake_system::

        name: RobotBodyGeometry
        input_ports:
        - pose
        output_ports:
        - geometry_pose

    - ``pose`` [u, v, θ] (m, m, rad) of point P (e.g. from
      DifferentialDrivePlant).
    - ``geometry_pose``: the body frame's pose for SceneGraph's
      ``source_pose`` input of :meth:`source_id`.

    The body is a cylinder of radius ``robot.body_radius`` and height
    ``BODY_HEIGHT`` about P, with proximity and illustration roles, and a
    small nose (illustration only) that shows the heading.
    """

    get_pose_input_port = port_accessor("_pose_input")
    get_geometry_pose_output_port = port_accessor("_geometry_pose_output")

    def __init__(self, scene_graph, *, name: str, robot: RobotParams = None,
                 color=(0.2, 0.4, 0.8, 1.0)):
        super().__init__()
        from pydrake.geometry import SceneGraph
        check_instance("RobotBodyGeometry", "scene_graph", scene_graph,
                       SceneGraph, "a pydrake SceneGraph", optional=False)
        robot = checked_params("RobotBodyGeometry", "robot", robot,
                               RobotParams)
        check_name("RobotBodyGeometry", "name", name)
        color = check_vector("RobotBodyGeometry", "color", color, 4,
                             "[r, g, b, a] (4 finite numbers)")
        self._source_id = scene_graph.RegisterSource(name)
        self._frame_id = scene_graph.RegisterFrame(
            self._source_id, GeometryFrame(f"{name}_body"))
        body = GeometryInstance(
            RigidTransform([0.0, 0.0, BODY_HEIGHT / 2.0]),
            Cylinder(robot.body_radius, BODY_HEIGHT), f"{name}_body")
        body.set_proximity_properties(ProximityProperties())
        body.set_illustration_properties(
            MakePhongIllustrationProperties(np.asarray(color)))
        self._body_id = scene_graph.RegisterGeometry(
            self._source_id, self._frame_id, body)
        nose = GeometryInstance(
            RigidTransform([robot.body_radius * 0.75, 0.0, BODY_HEIGHT]),
            Box(robot.body_radius * 0.5, 0.06, 0.02), f"{name}_nose")
        nose.set_illustration_properties(
            MakePhongIllustrationProperties(np.array([0.9, 0.9, 0.9, 1.0])))
        scene_graph.RegisterGeometry(self._source_id, self._frame_id, nose)
        self._pose_input = self.DeclareVectorInputPort("pose", 3)
        self._geometry_pose_output = self.DeclareAbstractOutputPort(
            "geometry_pose", lambda: AbstractValue.Make(FramePoseVector()),
            self._calc_geometry_pose,
            prerequisites_of_calc={
                self.input_port_ticket(self._pose_input.get_index())})

    def source_id(self):
        return self._source_id

    def body_geometry_ids(self) -> list:
        """The body's proximity geometry: what its own sonar excludes."""
        return [self._body_id]

    def _calc_geometry_pose(self, context, output):
        u, v, theta = self._pose_input.Eval(context)
        poses = output.get_mutable_value()
        poses.clear()
        poses.set_value(self._frame_id, RigidTransform(
            RollPitchYaw(0.0, 0.0, theta), [u, v, 0.0]))
