"""The differential-drive robot of eq. (2) as a sampled-data Drake system."""

import math

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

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


class DifferentialDrivePlant(LeafSystem):
    """Kinematics of eq. (2), integrated exactly over each period.

    .. pydrake_system::

        name: DifferentialDrivePlant
        input_ports:
        - wheel_velocities
        output_ports:
        - pose
        - applied_wheel_velocities

    - ``wheel_velocities`` [v_r, v_l] (m/s): commanded linear speeds of the
      right and left wheel, held over each period. Each is clipped to
      ±v_max, as a motor would saturate.
    - ``pose`` [u, v, θ] (m, m, rad): point P in the world frame, θ CCW from
      the u axis and not wrapped (it counts whole turns).
    - ``applied_wheel_velocities`` [v_r, v_l] (m/s): the clipped speeds the
      robot drove with over the last period (what encoders would read).

    The state is discrete and changes once per ``period`` (s); between
    updates the pose is the one at the last update time.
    """

    def __init__(self, *, robot: RobotParams = None, period: float = 0.1,
                 initial_pose=(0.0, 0.0, 0.0)):
        super().__init__()
        self._robot = robot or RobotParams()
        self._period = float(period)
        self._wheel_input = self.DeclareVectorInputPort(
            "wheel_velocities", 2)
        self._pose_state = self.DeclareDiscreteState(
            np.asarray(initial_pose, dtype=float))
        self._applied_state = self.DeclareDiscreteState(2)
        self._pose_output = self.DeclareStateOutputPort(
            "pose", self._pose_state)
        self._applied_output = self.DeclareStateOutputPort(
            "applied_wheel_velocities", self._applied_state)
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=self._period, offset_sec=0.0, update=self._update)

    @property
    def robot(self) -> RobotParams:
        return self._robot

    def get_wheel_velocities_input_port(self):
        return self._wheel_input

    def get_pose_output_port(self):
        return self._pose_output

    def get_applied_wheel_velocities_output_port(self):
        return self._applied_output

    def set_pose(self, context, pose) -> None:
        """Sets [u, v, θ] in this system's ``context``."""
        context.SetDiscreteState(self._pose_state, np.asarray(pose, float))

    def _update(self, context, discrete_state):
        v_max = self._robot.v_max
        v_r, v_l = self._wheel_input.Eval(context).tolist()
        v_r = min(max(v_r, -v_max), v_max)
        v_l = min(max(v_l, -v_max), v_max)
        pose = context.get_discrete_state(self._pose_state).get_value()
        discrete_state.set_value(self._pose_state, integrate_arc(
            pose.tolist(), v_r, v_l, self._robot.half_axle, self._period))
        discrete_state.set_value(self._applied_state, (v_r, v_l))
