"""The PI position controller that drives the wheels to the reference."""

import dataclasses
import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem_, ValueProducer
from pydrake.systems.scalar_conversion import TemplateSystem

from drake_adaptive.systems import _scalar
from drake_adaptive.mode import Mode
from drake_adaptive.params import (
    ControllerParams, PlannerParams, RobotParams, checked_params,
    copied_property, raise_problems, speed_problems, wrap_angle)
from drake_adaptive.systems._parameters import Tunable
from drake_adaptive.systems._ports import port_accessor


def tracking_errors(pose, reference) -> tuple[float, float]:
    """(along-track error, heading error) of ``reference`` seen from
    ``pose``: the reference's distance ahead along the heading, and the angle
    (rad, CCW) from the heading to the reference. Both are 0 when the
    reference is where the robot is."""
    du, dv = reference[0] - pose[0], reference[1] - pose[1]
    distance = math.hypot(du, dv)
    if distance < 1e-12:
        return 0.0, 0.0
    alpha = wrap_angle(math.atan2(dv, du) - pose[2])
    return distance * math.cos(alpha), alpha


def saturate(v_r: float, v_l: float, v_max: float) -> tuple[float, float, bool]:
    """Scales both wheel speeds by one factor so neither exceeds v_max; the
    path's curvature is kept. Returns (v_r, v_l, saturated)."""
    peak = max(abs(v_r), abs(v_l))
    if peak <= v_max:
        return v_r, v_l, False
    scale = v_max / peak
    return v_r * scale, v_l * scale, True


@dataclasses.dataclass
class ControllerTunables:
    """A controller's abstract parameter (see
    :mod:`drake_adaptive.systems._parameters`): its constructor's
    arguments, of which it reads the gains, the robot's half axle and
    v_max, and the planner's v_c."""

    controller: ControllerParams
    robot: RobotParams
    planner: PlannerParams


@TemplateSystem.define("PIController_")
def PIController_(T):

    class Impl(LeafSystem_[T], Tunable):
        """Wheel speeds that track the planner's reference (section III's
        "position control", a conventional PI scheme).

        .. pydrake_system::

            name: PIController
            input_ports:
            - pose
            - reference
            - mode
            output_ports:
            - wheel_velocities

        - ``pose`` [u, v, θ] (m, m, rad) of the robot.
        - ``reference`` [u_d, v_d] (m): the planner's desired position.
        - ``mode`` [m]: the planner's :class:`Mode` as a number.
        - ``wheel_velocities`` [v_r, v_l] (m/s), each within ±v_max.

        In motion tracking and obstacle avoidance the forward speed is
        kp · e_x (kp = ``controller.distance_gain()``: 1/period unless
        ``kp_distance`` is set) + ``ki_distance`` · ∫e_x, where e_x is how far
        the reference lies ahead along the heading (never negative: the
        sonars only see forward, so the robot does not back up), and the
        turn rate is ``kp_heading`` · α + ``ki_heading`` · ∫α, α being the
        bearing of the reference. v_r,l = v ± bω (eq. 2 inverted), scaled
        together to ±v_max. In self-rotation the output is eq. (11)
        (clockwise) or eq. (12) (counterclockwise) with speed v_c; once the
        goal is reached it is zero.

        The output is computed from the inputs as they stand (direct
        feedthrough), so the plant drives this period with this period's
        reference. The two integrals are discrete state, updated once per
        ``controller.period``; they are held while the wheels saturate (no
        wind-up) and cleared outside tracking and avoidance.

        Instantiated for float (``PIController``), AutoDiffXd and
        Expression (``ToAutoDiffXd()``, ``ToSymbolic()``). The float path
        uses the ``math`` module; the others write e_x and α as
        e_x = h·d, α = atan2(h×d, h·d) (h the heading, d the offset to the
        reference), which is smooth wherever d ≠ 0. The non-smooth parts —
        the ``max(e_x, 0)`` and ``max(0, v)`` that keep the robot from
        backing up, and the common scaling to ±v_max — take the active
        branch's derivative under AutoDiffXd and stay symbolic
        ``max``/``if_then_else`` under Expression. The mode selects the law
        and must have a constant value (it is read as a number under every
        scalar type).

        The constructor checks its parameters (each group's ``validate``,
        and v_c and d_n/Δt against v_max: ``ValueError`` naming the field)
        and keeps copies of them. They are also the defaults of its one
        abstract parameter, a :class:`ControllerTunables`
        (``get_tunables``, ``set_tunables``); a context may hold others
        but for ``controller.period``, the period of its update.
        """

        get_pose_input_port = port_accessor("_pose_input")
        get_reference_input_port = port_accessor("_reference_input")
        get_mode_input_port = port_accessor("_mode_input")
        get_wheel_velocities_output_port = port_accessor("_wheel_output")

        def _construct(self, *, controller: ControllerParams = None,
                       robot: RobotParams = None,
                       planner: PlannerParams = None, converter=None):
            LeafSystem_[T].__init__(self, converter=converter)
            gains, robot, planner = (
                checked_params("PIController", argument, value, kind)
                for argument, value, kind in (
                    ("controller", controller, ControllerParams),
                    ("robot", robot, RobotParams),
                    ("planner", planner, PlannerParams)))
            raise_problems(gains.problems() + robot.problems()
                           + planner.problems()
                           + speed_problems(planner, robot), "PIController")
            self._gains, self._robot, self._planner = gains, robot, planner
            self._v_c = planner.v_c
            self._declare_tunables(ControllerTunables(
                controller=gains, robot=robot, planner=planner),
                self._rebuilt)
            self._pose_input = self.DeclareVectorInputPort("pose", 3)
            self._reference_input = self.DeclareVectorInputPort(
                "reference", 2)
            self._mode_input = self.DeclareVectorInputPort("mode", 1)
            self._integral_state = self.DeclareDiscreteState(2)
            # The float path must stay lean (it runs every control tick);
            # the generic one serves AutoDiffXd and Expression.
            if T == float:
                calc, integrate = self._calc_wheel_velocities, self._integrate
                # The command (wheel speeds, saturation, errors) is wanted
                # twice per tick, by the plant through the output and by
                # the integrals' update; computed once, in the Context's
                # cache (so nothing is kept on the system).
                self._command_cache = self.DeclareCacheEntry(
                    "command", ValueProducer(
                        allocate=AbstractValue.Make(_NO_COMMAND).Clone,
                        calc=self._calc_command),
                    prerequisites_of_calc={
                        self.input_port_ticket(
                            self._pose_input.get_index()),
                        self.input_port_ticket(
                            self._reference_input.get_index()),
                        self.input_port_ticket(
                            self._mode_input.get_index()),
                        self.discrete_state_ticket(self._integral_state),
                        self.tunables_ticket()})
            else:
                calc = self._calc_wheel_velocities_generic
                integrate = self._integrate_generic
            # The float output is the command cache's (its prerequisites
            # are the ones that matter); the generic one reads the inputs.
            self._wheel_output = self.DeclareVectorOutputPort(
                "wheel_velocities", 2, calc, prerequisites_of_calc=(
                    {self._command_cache.ticket()} if T == float else
                    {self.all_sources_ticket()}))
            self.DeclarePeriodicDiscreteUpdateEvent(
                period_sec=self._gains.period, offset_sec=0.0,
                update=integrate)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, controller=other._gains,
                            robot=other._robot, planner=other._planner,
                            converter=converter)

        def _rebuilt(self, tunables: ControllerTunables):
            """This controller built from ``tunables`` (its twin)."""
            period = tunables.controller.period
            if period != self._gains.period:
                raise ValueError(
                    "PIController: controller.period is fixed when the "
                    f"controller is built ({self._gains.period:g} s), got "
                    f"{period!r}")
            return Impl(controller=tunables.controller,
                        robot=tunables.robot, planner=tunables.planner)

        controller = copied_property(
            "_gains", "A copy of the gains and period (ControllerParams).")

        robot = copied_property(
            "_robot",
            "A copy of the robot parameters (half axle, v_max) (RobotParams).")

        @property
        def period(self) -> float:
            return self._gains.period

        def command(self, mode: Mode, pose, reference, integrals
                    ) -> tuple[float, float, bool]:
            """(v_r, v_l, saturated) for the given inputs and integrals."""
            if T == float:
                return self._command(int(mode), pose, reference,
                                     integrals)[:3]
            return self._command_generic(int(mode), pose, reference,
                                         integrals)[:3]

        def _command(self, mode: int, pose, reference, integrals):
            """(v_r, v_l, saturated, e_x, α); the errors are 0 outside
            tracking and avoidance."""
            if mode == _CW:
                return -self._v_c, self._v_c, False, 0.0, 0.0  # eq. (11)
            if mode == _CCW:
                return self._v_c, -self._v_c, False, 0.0, 0.0  # eq. (12)
            if mode == _REACHED:
                return 0.0, 0.0, False, 0.0, 0.0
            g = self._gains
            e_x, alpha = tracking_errors(pose, reference)
            speed = max(0.0, g.distance_gain() * max(e_x, 0.0)
                        + g.ki_distance * integrals[0])
            omega = g.kp_heading * alpha + g.ki_heading * integrals[1]
            b = self._robot.half_axle
            v_r, v_l, saturated = saturate(
                speed + b * omega, speed - b * omega, self._robot.v_max)
            return v_r, v_l, saturated, e_x, alpha

        def _command_generic(self, mode, pose, reference, integrals):
            """:meth:`_command` on AutoDiffXd or Expression; ``saturated``
            is a bool (AutoDiffXd) or a Formula (Expression). A ``mode``
            that is not a number (a symbolic mode) selects the law with
            ``if_then_else``."""
            if isinstance(mode, int) and mode in (_CW, _CCW, _REACHED):
                return self._command(mode, pose, reference, integrals)
            m = _scalar.ops(T)
            g = self._gains
            du, dv = reference[0] - pose[0], reference[1] - pose[1]
            if not m.symbolic and math.hypot(
                    _scalar.value(du), _scalar.value(dv)) < 1e-12:
                e_x = alpha = 0.0 * du  # as the float path; no 0/0
            else:
                c, s = m.cos(pose[2]), m.sin(pose[2])
                e_x = du * c + dv * s
                alpha = m.atan2(dv * c - du * s, e_x)
            speed = m.max(0.0, g.distance_gain() * m.max(e_x, 0.0)
                          + g.ki_distance * integrals[0])
            omega = g.kp_heading * alpha + g.ki_heading * integrals[1]
            b, v_max = self._robot.half_axle, self._robot.v_max
            v_r, v_l = speed + b * omega, speed - b * omega
            peak = m.max(m.abs(v_r), m.abs(v_l))
            if m.symbolic:
                saturated = peak > v_max
            else:
                saturated = _scalar.value(peak) > v_max
            scale = m.where(saturated, v_max / peak, 1.0)
            v_r, v_l = v_r * scale, v_l * scale
            if not isinstance(mode, int):
                for k, (right, left) in ((_CW, (-self._v_c, self._v_c)),
                                         (_CCW, (self._v_c, -self._v_c)),
                                         (_REACHED, (0.0, 0.0))):
                    v_r = m.where(_is_mode(mode, k), right, v_r)
                    v_l = m.where(_is_mode(mode, k), left, v_l)
            return v_r, v_l, saturated, e_x, alpha

        def _inputs(self, context):
            return (round(self._mode_input.Eval(context).tolist()[0]),
                    self._pose_input.Eval(context).tolist(),
                    self._reference_input.Eval(context).tolist(),
                    context.get_discrete_state(
                        self._integral_state).get_value().tolist())

        def _inputs_generic(self, context):
            mode = self._mode_input.Eval(context)[0]
            if _scalar.is_number(mode):
                mode = int(round(_scalar.value(mode)))
            return (mode, self._pose_input.Eval(context),
                    self._reference_input.Eval(context),
                    context.get_discrete_state(
                        self._integral_state).CopyToVector())

        def _calc_command(self, context, value):
            mode, pose, reference, integrals = self._inputs(context)
            value.set_value((mode, integrals) + self._twin(
                context)._command(mode, pose, reference, integrals))

        def _calc_wheel_velocities(self, context, output):
            output.SetFromVector(
                self._command_cache.Eval(context)[2:4])

        def _calc_wheel_velocities_generic(self, context, output):
            v_r, v_l = self._twin(context)._command_generic(
                *self._inputs_generic(context))[:2]
            output.SetFromVector(np.array([v_r, v_l], dtype=object))

        def _integrate(self, context, discrete_state):
            mode, integrals, _, _, saturated, e_x, alpha = (
                self._command_cache.Eval(context))
            if mode not in _TRACKING_MODES:
                discrete_state.set_value(self._integral_state, (0.0, 0.0))
                return
            if saturated:
                return
            dt = self._gains.period
            discrete_state.set_value(self._integral_state, (
                integrals[0] + max(e_x, 0.0) * dt,
                integrals[1] + alpha * dt))

        def _integrate_generic(self, context, discrete_state):
            mode, pose, reference, integrals = self._inputs_generic(context)
            if isinstance(mode, int) and mode not in _TRACKING_MODES:
                discrete_state.set_value(
                    self._integral_state, np.zeros(2) * integrals)
                return
            _, _, saturated, e_x, alpha = self._twin(
                context)._command_generic(mode, pose, reference, integrals)
            m = _scalar.ops(T)
            dt = self._gains.period
            held = [m.where(saturated, integrals[0],
                            integrals[0] + m.max(e_x, 0.0) * dt),
                    m.where(saturated, integrals[1],
                            integrals[1] + alpha * dt)]
            if not isinstance(mode, int):
                tracking = _scalar.sym.logical_or(
                    _is_mode(mode, _TRACKING_MODES[0]),
                    _is_mode(mode, _TRACKING_MODES[1]))
                held = [m.where(tracking, x, 0.0) for x in held]
            discrete_state.set_value(self._integral_state, np.array(held))

    return Impl


PIController = PIController_[None]
"""The float instantiation of :class:`PIController_`."""


_CW, _CCW, _REACHED = (int(Mode.SELF_ROTATION_CW), int(Mode.SELF_ROTATION_CCW),
                       int(Mode.GOAL_REACHED))
_TRACKING_MODES = (int(Mode.MOTION_TRACKING), int(Mode.OBSTACLE_AVOIDANCE))


_NO_COMMAND = (0, [0.0, 0.0], 0.0, 0.0, False, 0.0, 0.0)
"""The shape of the cached command: (mode, integrals, v_r, v_l, saturated,
e_x, α)."""


def _is_mode(mode, k: int):
    """The Formula "``mode`` is the integer ``k``" for a symbolic mode."""
    return abs(mode - k) < 0.5
