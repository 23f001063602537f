"""The planar pose [u, v, θ] of a MultibodyPlant robot, from its chassis."""

import dataclasses
import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem

from drake_adaptive.params import POSITIVE, number_problem, raise_problems
from drake_adaptive.systems._parameters import Tunable
from drake_adaptive.systems._ports import port_accessor


@dataclasses.dataclass
class BodyPoint:
    """:class:`PlanarBodyPose`'s abstract parameter (see
    :mod:`drake_adaptive.systems._parameters`): P and the heading in the
    chassis frame."""

    offset: tuple
    heading_offset: float


class PlanarBodyPose(LeafSystem, Tunable):
    """The pose of the paper's point P of a robot simulated as a
    MultibodyPlant, for the sonar, planner and controller.

    .. pydrake_system::

        name: PlanarBodyPose
        input_ports:
        - body_poses
        output_ports:
        - pose

    - ``body_poses``: the plant's ``body_poses`` output (X_WB of every
      body).
    - ``pose`` [u, v, θ] (m, m, rad): P in the world frame, θ CCW from the
      u axis, *not* wrapped (as ``DifferentialDrivePlant.pose``: it counts
      whole turns, which the judge's spin rule reads).

    P is the point ``offset`` [x, y] (m) of the chassis frame, and the
    heading is the chassis frame's x axis turned by ``heading_offset``
    (rad) about z, both projected on the floor (the chassis may roll and
    pitch a little on its suspension of contacts).

    **Choice (unwrapping).** A body's yaw comes out of its rotation in
    (−π, π]. The system keeps the last θ it reported as state, refreshed
    every ``period`` (s, the planner's), and reports the yaw's branch
    nearest it; this is right while the robot turns less than π per
    period (the paper's robot turns at most 2·v_max/(2b)·Δt ≈ 0.24 rad).
    The output reads the plant's present poses (direct feedthrough), so
    nothing lags. ``offset`` and ``heading_offset`` are the defaults of its
    abstract parameter (a :class:`BodyPoint`); ``initial_theta`` that of
    its state (:meth:`set_theta`).
    """

    get_body_poses_input_port = port_accessor("_poses_input")
    get_pose_output_port = port_accessor("_pose_output")

    def __init__(self, *, body_index, offset=(0.0, 0.0),
                 heading_offset: float = 0.0, period: float,
                 initial_theta: float = 0.0):
        LeafSystem.__init__(self)
        problem = number_problem(period, POSITIVE)
        raise_problems([("period", problem)] if problem else [],
                       "PlanarBodyPose")
        self._body = int(body_index)
        self._offset = (float(offset[0]), float(offset[1]))
        self._heading_offset = float(heading_offset)
        self._period = float(period)
        self._declare_tunables(BodyPoint(
            offset=self._offset, heading_offset=self._heading_offset),
            self._rebuilt)
        self._poses_input = self.DeclareAbstractInputPort(
            "body_poses", AbstractValue.Make([RigidTransform()]))
        self._theta_state = self.DeclareDiscreteState([float(initial_theta)])
        self._pose_output = self.DeclareVectorOutputPort(
            "pose", 3, self._calc_pose, prerequisites_of_calc={
                self.input_port_ticket(self._poses_input.get_index()),
                self.discrete_state_ticket(self._theta_state),
                self.tunables_ticket()})
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=float(period), offset_sec=0.0, update=self._remember)

    def planar_pose(self, X_WB: RigidTransform, last_theta: float):
        """[u, v, θ] of P for the chassis pose ``X_WB``, θ on the branch
        nearest ``last_theta``."""
        R = X_WB.rotation().matrix()
        yaw = math.atan2(R[1, 0], R[0, 0])
        c, s = math.cos(yaw), math.sin(yaw)
        x, y = self._offset
        p = X_WB.translation()
        theta = yaw + self._heading_offset
        theta += 2.0 * math.pi * round((last_theta - theta) / (2.0 * math.pi))
        return [p[0] + c * x - s * y, p[1] + s * x + c * y, theta]

    def set_theta(self, context, theta: float) -> None:
        """Sets the last reported θ (rad) in this system's ``context``: the
        start's heading, for a start set in the context."""
        context.SetDiscreteState(self._theta_state, [float(theta)])

    def _rebuilt(self, point: BodyPoint):
        return PlanarBodyPose(body_index=self._body, offset=point.offset,
                              heading_offset=point.heading_offset,
                              period=self._period)

    def _calc_pose(self, context, output):
        X_WB = self._poses_input.Eval(context)[self._body]
        last = context.get_discrete_state(self._theta_state).get_value()[0]
        output.SetFromVector(self._twin(context).planar_pose(X_WB, last))

    def _remember(self, context, discrete_state):
        discrete_state.set_value(
            self._theta_state,
            np.array([self._pose_output.Eval(context)[2]]))
