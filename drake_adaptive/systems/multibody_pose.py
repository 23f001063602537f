"""The planar pose [u, v, θ] of a MultibodyPlant robot, from its chassis."""

import dataclasses
import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform_
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.framework import LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from drake_adaptive.params import (
    POSITIVE, check_instance, check_vector, number_problem, raise_problems)
from drake_adaptive.systems import _scalar
from drake_adaptive.systems._parameters import Tunable
from drake_adaptive.systems._ports import port_accessor


@dataclasses.dataclass
class BodyPoint:
    """:class:`PlanarBodyPose`'s abstract parameter (see
    :mod:`drake_adaptive.systems._parameters`): P and the heading in the
    chassis frame."""

    offset: tuple
    heading_offset: float


@TemplateSystem.define("PlanarBodyPose_")
def PlanarBodyPose_(T):

    class Impl(LeafSystem_[T], Tunable):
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
        - ``pose`` [u, v, θ] (m, m, rad): P in the world frame, θ CCW from
          the u axis, *not* wrapped (as ``DifferentialDrivePlant.pose``: it
          counts whole turns, which the judge's spin rule reads).

        P is the point ``offset`` [x, y] (m) of the chassis frame, and the
        heading is the chassis frame's x axis turned by ``heading_offset``
        (rad) about z, both projected on the floor (the chassis may roll
        and pitch a little on its suspension of contacts).

        **Choice (unwrapping).** A body's yaw comes out of its rotation in
        (−π, π]. The system keeps the last θ it reported as state,
        refreshed every ``period`` (s, the planner's), and reports the
        yaw's branch nearest it; this is right while the robot turns less
        than π per period (the paper's robot turns at most
        2·v_max/(2b)·Δt ≈ 0.24 rad). The output reads the plant's present
        poses (direct feedthrough), so nothing lags. ``offset`` and
        ``heading_offset`` are the defaults of its abstract parameter (a
        :class:`BodyPoint`); ``initial_theta`` that of its state
        (:meth:`set_theta`).

        Instantiated for float (``PlanarBodyPose``), AutoDiffXd and
        Expression (``ToAutoDiffXd()``, ``ToSymbolic()``), as the
        MultibodyPlant it reads is. The branch (a whole number of turns) is
        a step function: under AutoDiffXd it is chosen on the values (its
        derivative is zero, so θ's is the yaw's); under Expression it is
        ``floor((θ_last − θ)/2π + 1/2)``, which agrees with the float path
        except exactly half a turn away, where either branch is as near.
        A converted copy keeps the tunables' defaults, and runs a
        context's :class:`BodyPoint` as the float system does (a twin of
        its own scalar type; Drake copies the abstract parameter when it
        converts a context).
        """

        get_body_poses_input_port = port_accessor("_poses_input")
        get_pose_output_port = port_accessor("_pose_output")

        def _construct(self, *, body_index, offset=(0.0, 0.0),
                       heading_offset: float = 0.0, period: float,
                       initial_theta: float = 0.0, converter=None):
            LeafSystem_[T].__init__(self, converter=converter)
            owner = "PlanarBodyPose"
            problems = [(name, message) for name, value, allowed in (
                ("period", period, POSITIVE),
                ("heading_offset", heading_offset, None),
                ("initial_theta", initial_theta, None))
                for message in [number_problem(value, allowed)] if message]
            raise_problems(problems, owner)
            check_instance(owner, "body_index", body_index, (int, BodyIndex),
                           "a BodyIndex (or an int)", optional=False)
            offset = check_vector(owner, "offset", offset, 2,
                                  "[x, y] (2 finite numbers of metres)")
            self._body = int(body_index)
            self._offset = (float(offset[0]), float(offset[1]))
            self._heading_offset = float(heading_offset)
            self._period = float(period)
            self._initial_theta = float(initial_theta)
            self._declare_tunables(BodyPoint(
                offset=self._offset, heading_offset=self._heading_offset),
                self._rebuilt)
            self._poses_input = self.DeclareAbstractInputPort(
                "body_poses", AbstractValue.Make([RigidTransform_[T]()]))
            self._theta_state = self.DeclareDiscreteState(
                [self._initial_theta])
            self._pose_output = self.DeclareVectorOutputPort(
                "pose", 3, self._calc_pose, prerequisites_of_calc={
                    self.input_port_ticket(self._poses_input.get_index()),
                    self.discrete_state_ticket(self._theta_state),
                    self.tunables_ticket()})
            self.DeclarePeriodicDiscreteUpdateEvent(
                period_sec=self._period, offset_sec=0.0,
                update=self._remember)

        def _construct_copy(self, other, converter=None):
            # The tunables' defaults are the constructor's values.
            point = other._tunables_default
            Impl._construct(self, body_index=other._body,
                            offset=point.offset,
                            heading_offset=point.heading_offset,
                            period=other._period,
                            initial_theta=other._initial_theta,
                            converter=converter)

        def set_theta(self, context, theta: float) -> None:
            """Sets the last reported θ (rad) in this system's ``context``:
            the start's heading, for a start set in the context."""
            context.SetDiscreteState(self._theta_state, [float(theta)])

        def _rebuilt(self, point: BodyPoint):
            """This system built from ``point`` (its twin)."""
            return Impl(body_index=self._body, offset=point.offset,
                        heading_offset=point.heading_offset,
                        period=self._period)

        def planar_pose(self, X_WB, last_theta):
            """[u, v, θ] of P for the chassis pose ``X_WB``, θ on the
            branch nearest ``last_theta``."""
            R = X_WB.rotation().matrix()
            p = X_WB.translation()
            x, y = self._offset
            if T == float:
                yaw = math.atan2(R[1, 0], R[0, 0])
                c, s = math.cos(yaw), math.sin(yaw)
                theta = yaw + self._heading_offset
                theta += 2.0 * math.pi * round(
                    (last_theta - theta) / (2.0 * math.pi))
            else:
                m = _scalar.ops(T)
                yaw = m.atan2(R[1, 0], R[0, 0])
                c, s = m.cos(yaw), m.sin(yaw)
                theta = yaw + self._heading_offset
                turns = (last_theta - theta) / (2.0 * math.pi)
                if m.symbolic:
                    theta += 2.0 * math.pi * _scalar.sym.floor(turns + 0.5)
                else:
                    theta += 2.0 * math.pi * round(_scalar.value(turns))
            return [p[0] + c * x - s * y, p[1] + s * x + c * y, theta]

        def _calc_pose(self, context, output):
            X_WB = self._poses_input.Eval(context)[self._body]
            last = context.get_discrete_state(
                self._theta_state).GetAtIndex(0)
            pose = self._twin(context).planar_pose(X_WB, last)
            output.SetFromVector(pose if T == float else np.array(
                pose, dtype=object))

        def _remember(self, context, discrete_state):
            discrete_state.set_value(
                self._theta_state,
                np.array([self._pose_output.Eval(context)[2]],
                         dtype=_scalar.dtype(T)))

    return Impl


PlanarBodyPose = PlanarBodyPose_[None]
"""The float instantiation of :class:`PlanarBodyPose_`."""
