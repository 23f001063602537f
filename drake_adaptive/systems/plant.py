"""The differential-drive robot of eq. (2) as a sampled-data Drake system."""

import math

import numpy as np
from pydrake.systems.framework import LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from drake_adaptive.systems import _scalar
from drake_adaptive.params import (
    POSITIVE, RobotParams, checked_params, copied_property, number_problem,
    numbers_problems, raise_problems)
from drake_adaptive.systems._parameters import Tunable
from drake_adaptive.systems._ports import port_accessor

POSE, APPLIED = slice(0, 3), slice(3, 5)
"""Where the pose [u, v, θ] and the applied wheel speeds [v_r, v_l] sit in
the plant's one discrete state vector."""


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

    class Impl(LeafSystem_[T], Tunable):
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
          to ±v_max, as a motor would saturate. With ``robot.a_max`` > 0
          the drive ramps both wheels from the speeds applied over the
          last period towards the command by one factor, so that neither
          changes by more than a_max · period (**choice**: a common factor,
          as the controller's ``saturate`` keeps the path's curvature; two
          wheels ramped each on its own turned a robot told to spin while
          it still rolled forward, the outer wheel slowing last). The
          applied speeds stay within ±v_max: both ends of the ramp are.
        - ``pose`` [u, v, θ] (m, m, rad): point P in the world frame, θ CCW
          from the u axis and not wrapped (it counts whole turns).
        - ``applied_wheel_velocities`` [v_r, v_l] (m/s): the clipped (and
          rate-limited) speeds the robot drove with over the last period
          (what encoders would read).

        The state is one discrete vector [u, v, θ, v_r, v_l] (one group,
        so that ``pydrake.systems.primitives.Linearize`` accepts the plant;
        ``POSE`` and ``APPLIED`` slice it) and changes once per ``period``
        (s); between updates the pose is the one at the last update time.
        The constructor checks ``robot`` (``RobotParams.validate``), the
        period and the initial pose, raising ``ValueError`` naming the
        field, and keeps a copy of ``robot``: the default of the plant's
        one abstract parameter (a RobotParams, ``get_tunables``,
        ``set_tunables``; see :mod:`drake_adaptive.systems._parameters`).
        The initial pose is the default of the state (``set_pose``).

        Instantiated for float (``DifferentialDrivePlant``, the same as
        ``DifferentialDrivePlant_[float]``), AutoDiffXd and Expression, and
        converts between them (``ToAutoDiffXd()``, ``ToSymbolic()``). The
        float instantiation runs on the ``math`` module; the others evaluate
        the same update with ``pydrake.math`` functions. The clip to ±v_max
        is ``min``/``max``: under AutoDiffXd its derivative is that of the
        active branch (0 for a clipped wheel), under Expression it stays a
        symbolic ``min``/``max``; so is the acceleration limit. The arc of eq. (2) is written as its chord
        (length v·Δt·sinc(ωΔt/2) along θ + ωΔt/2), which is smooth through
        ω = 0 so that derivatives at straight-line motion are exact.
        """

        get_wheel_velocities_input_port = port_accessor("_wheel_input")
        get_pose_output_port = port_accessor("_pose_output")
        get_applied_wheel_velocities_output_port = port_accessor(
            "_applied_output")

        def _construct(self, *, robot: RobotParams = None,
                       period: float = 0.1, initial_pose=(0.0, 0.0, 0.0),
                       converter=None):
            LeafSystem_[T].__init__(self, converter=converter)
            robot = checked_params("DifferentialDrivePlant", "robot", robot,
                                   RobotParams)
            problems = robot.problems()
            message = number_problem(period, POSITIVE)
            if message:
                problems.append(("period", message))
            pose_problems = numbers_problems("initial_pose", initial_pose)
            if not pose_problems and len(initial_pose) != 3:
                pose_problems = [("initial_pose", "expected [u, v, theta] "
                                  f"(3 numbers), got {len(initial_pose)}")]
            raise_problems(problems + pose_problems,
                           "DifferentialDrivePlant")
            self._robot = robot
            self._v_max = float(robot.v_max)
            self._half_axle = float(robot.half_axle)
            # Largest change of a wheel's speed in one period; inf: none.
            self._dv_max = (float(robot.a_max) * float(period)
                            if robot.a_max > 0.0 else math.inf)
            self._period = float(period)
            self._initial_pose = tuple(float(x) for x in initial_pose)
            self._declare_tunables(robot, self._rebuilt)
            self._wheel_input = self.DeclareVectorInputPort(
                "wheel_velocities", 2)
            self._state = self.DeclareDiscreteState(
                np.asarray(self._initial_pose + (0.0, 0.0), dtype=float))
            ticket = {self.discrete_state_ticket(self._state)}
            self._pose_output = self.DeclareVectorOutputPort(
                "pose", 3, self._state_rows(POSE),
                prerequisites_of_calc=ticket)
            self._applied_output = self.DeclareVectorOutputPort(
                "applied_wheel_velocities", 2, self._state_rows(APPLIED),
                prerequisites_of_calc=ticket)
            # The float path must stay lean (it runs every control tick of
            # every simulation); the generic one serves the other scalars.
            update = self._update if T == float else self._update_generic
            self.DeclarePeriodicDiscreteUpdateEvent(
                period_sec=self._period, offset_sec=0.0, update=update)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, robot=other._robot, period=other._period,
                            initial_pose=other._initial_pose,
                            converter=converter)

        def _rebuilt(self, robot: RobotParams):
            """This plant built from ``robot`` (its twin)."""
            if not isinstance(robot, RobotParams):
                raise TypeError("DifferentialDrivePlant: robot must be a "
                                f"RobotParams, got {type(robot).__name__}")
            return Impl(robot=robot, period=self._period,
                        initial_pose=self._initial_pose)

        robot = copied_property(
            "_robot", "A copy of the robot's parameters (RobotParams).")

        @property
        def period(self) -> float:
            return self._period

        def set_pose(self, context, pose) -> None:
            """Sets [u, v, θ] in this system's ``context``."""
            state = context.get_discrete_state(self._state).CopyToVector()
            state[POSE] = np.asarray(pose, dtype=_scalar.dtype(T))
            context.SetDiscreteState(self._state, state)

        def _state_rows(self, rows):
            """The calc of an output that is the state's ``rows``: read in
            place for float, copied for AutoDiffXd and Expression (object
            arrays cannot be referenced)."""
            state = self._state
            if T == float:
                return lambda context, output: output.SetFromVector(
                    context.get_discrete_state(state).get_value()[rows])
            return lambda context, output: output.SetFromVector(
                context.get_discrete_state(state).CopyToVector()[rows])

        def _update(self, context, discrete_state):
            rules = self._twin(context)
            v_max = rules._v_max
            v_r, v_l = self._wheel_input.Eval(context).tolist()
            v_r = min(max(v_r, -v_max), v_max)
            v_l = min(max(v_l, -v_max), v_max)
            state = context.get_discrete_state(self._state).get_value()
            u, v, theta = state[POSE].tolist()
            dv = rules._dv_max
            if dv < math.inf:
                last_r, last_l = state[APPLIED].tolist()
                d_r, d_l = v_r - last_r, v_l - last_l
                scale = dv / max(abs(d_r), abs(d_l), dv)
                v_r, v_l = last_r + scale * d_r, last_l + scale * d_l
            discrete_state.set_value(self._state, integrate_arc(
                (u, v, theta), v_r, v_l, rules._half_axle, self._period)
                + (v_r, v_l))

        def _update_generic(self, context, discrete_state):
            m = _scalar.ops(T)
            rules = self._twin(context)
            v_max = rules._v_max
            v_r, v_l = self._wheel_input.Eval(context)
            v_r = m.min(m.max(v_r, -v_max), v_max)
            v_l = m.min(m.max(v_l, -v_max), v_max)
            state = context.get_discrete_state(self._state).CopyToVector()
            u, v, theta = state[POSE]
            dv = rules._dv_max
            if dv < math.inf:
                last_r, last_l = state[APPLIED]
                d_r, d_l = v_r - last_r, v_l - last_l
                scale = dv / m.max(m.max(m.abs(d_r), m.abs(d_l)), dv)
                v_r, v_l = last_r + scale * d_r, last_l + scale * d_l
            dt = self._period
            turn = (v_r - v_l) / (2.0 * rules._half_axle) * dt
            chord = 0.5 * (v_r + v_l) * dt * m.sinc(0.5 * turn)
            mid = theta + 0.5 * turn
            discrete_state.set_value(self._state, np.array(
                [u + chord * m.cos(mid), v + chord * m.sin(mid),
                 theta + turn, v_r, v_l]))

    return Impl


DifferentialDrivePlant = DifferentialDrivePlant_[None]
"""The float instantiation of :class:`DifferentialDrivePlant_`."""
