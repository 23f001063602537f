"""The differential-drive robot of eq. (2) as a sampled-data Drake system."""

import math

import numpy as np
from pydrake.systems.framework import LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from drake_adaptive.systems import _scalar
from drake_adaptive.params import RobotParams


def integrate_arc(pose, v_r: float, v_l: float, half_axle: float,
                  duration: float) -> tuple[float, float, float]:
    """Exact solution of eq. (2) over ``duration`` with the wheel speeds held.

    With v = (v_r + v_l)/2 and ω = (v_r - v_l)/2b constant, point P moves on
    a circular arc of radius v/ω (a straight line when ω = 0)."""
    u, v, theta = pose
    speed = 0.5 * (v_r + v_l)
    omega = (v_r - v_l) / (2.0 * half_axle)
    turn = omega * duration
    if abs(turn) < 1e-9:
        # Straight line; the first-order arc correction keeps the limit exact
        # to rounding as ω -> 0.
        mid = theta + 0.5 * turn
        return (u + speed * duration * math.cos(mid),
                v + speed * duration * math.sin(mid), theta + turn)
    radius = speed / omega
    return (u + radius * (math.sin(theta + turn) - math.sin(theta)),
            v - radius * (math.cos(theta + turn) - math.cos(theta)),
            theta + turn)


@TemplateSystem.define("DifferentialDrivePlant_")
def DifferentialDrivePlant_(T):

    class Impl(LeafSystem_[T]):
        """Kinematics of eq. (2), integrated exactly over each period.

        .. pydrake_system::

            name: DifferentialDrivePlant
            input_ports:
            - wheel_velocities
            output_ports:
            - pose
            - applied_wheel_velocities

        - ``wheel_velocities`` [v_r, v_l] (m/s): commanded linear speeds of
          the right and left wheel, held over each period. Each is clipped
          to ±v_max, as a motor would saturate.
        - ``pose`` [u, v, θ] (m, m, rad): point P in the world frame, θ CCW
          from the u axis and not wrapped (it counts whole turns).
        - ``applied_wheel_velocities`` [v_r, v_l] (m/s): the clipped speeds
          the robot drove with over the last period (what encoders would
          read).

        The state is discrete and changes once per ``period`` (s); between
        updates the pose is the one at the last update time.

        Instantiated for float (``DifferentialDrivePlant``, the same as
        ``DifferentialDrivePlant_[float]``), AutoDiffXd and Expression, and
        converts between them (``ToAutoDiffXd()``, ``ToSymbolic()``). The
        float instantiation runs on the ``math`` module; the others evaluate
        the same update with ``pydrake.math`` functions. The clip to ±v_max
        is ``min``/``max``: under AutoDiffXd its derivative is that of the
        active branch (0 for a clipped wheel), under Expression it stays a
        symbolic ``min``/``max``. The arc of eq. (2) is written as its chord
        (length v·Δt·sinc(ωΔt/2) along θ + ωΔt/2), which is smooth through
        ω = 0 so that derivatives at straight-line motion are exact.
        """

        def _construct(self, *, robot: RobotParams = None,
                       period: float = 0.1, initial_pose=(0.0, 0.0, 0.0),
                       converter=None):
            LeafSystem_[T].__init__(self, converter=converter)
            self._robot = robot or RobotParams()
            self._period = float(period)
            self._initial_pose = tuple(float(x) for x in initial_pose)
            self._wheel_input = self.DeclareVectorInputPort(
                "wheel_velocities", 2)
            self._pose_state = self.DeclareDiscreteState(
                np.asarray(self._initial_pose, dtype=float))
            self._applied_state = self.DeclareDiscreteState(2)
            self._pose_output = self.DeclareStateOutputPort(
                "pose", self._pose_state)
            self._applied_output = self.DeclareStateOutputPort(
                "applied_wheel_velocities", self._applied_state)
            # The float path must stay lean (it runs every control tick of
            # every simulation); the generic one serves the other scalars.
            update = self._update if T == float else self._update_generic
            self.DeclarePeriodicDiscreteUpdateEvent(
                period_sec=self._period, offset_sec=0.0, update=update)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, robot=other._robot, period=other._period,
                            initial_pose=other._initial_pose,
                            converter=converter)

        @property
        def robot(self) -> RobotParams:
            return self._robot

        @property
        def period(self) -> float:
            return self._period

        def get_wheel_velocities_input_port(self):
            return self._wheel_input

        def get_pose_output_port(self):
            return self._pose_output

        def get_applied_wheel_velocities_output_port(self):
            return self._applied_output

        def set_pose(self, context, pose) -> None:
            """Sets [u, v, θ] in this system's ``context``."""
            context.SetDiscreteState(
                self._pose_state, np.asarray(pose, dtype=_scalar.dtype(T)))

        def _update(self, context, discrete_state):
            v_max = self._robot.v_max
            v_r, v_l = self._wheel_input.Eval(context).tolist()
            v_r = min(max(v_r, -v_max), v_max)
            v_l = min(max(v_l, -v_max), v_max)
            pose = context.get_discrete_state(self._pose_state).get_value()
            discrete_state.set_value(self._pose_state, integrate_arc(
                pose.tolist(), v_r, v_l, self._robot.half_axle,
                self._period))
            discrete_state.set_value(self._applied_state, (v_r, v_l))

        def _update_generic(self, context, discrete_state):
            m = _scalar.ops(T)
            v_max = self._robot.v_max
            v_r, v_l = self._wheel_input.Eval(context)
            v_r = m.min(m.max(v_r, -v_max), v_max)
            v_l = m.min(m.max(v_l, -v_max), v_max)
            u, v, theta = context.get_discrete_state(
                self._pose_state).CopyToVector()
            dt = self._period
            turn = (v_r - v_l) / (2.0 * self._robot.half_axle) * dt
            chord = 0.5 * (v_r + v_l) * dt * m.sinc(0.5 * turn)
            mid = theta + 0.5 * turn
            discrete_state.set_value(self._pose_state, np.array(
                [u + chord * m.cos(mid), v + chord * m.sin(mid),
                 theta + turn]))
            discrete_state.set_value(self._applied_state,
                                     np.array([v_r, v_l]))

    return Impl


DifferentialDrivePlant = DifferentialDrivePlant_[None]
"""The float instantiation of :class:`DifferentialDrivePlant_`."""
