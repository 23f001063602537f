"""Wheel-speed commands for a MultibodyPlant robot's wheel actuators."""

import dataclasses

import numpy as np
from pydrake.multibody.tree import PdControllerGains
from pydrake.systems.framework import LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from drake_adaptive.params import (
    POSITIVE, WheelDriveParams, check_bool, check_instance, copied_property,
    frozen_copy, number_problem, raise_problems)
from drake_adaptive.systems import _scalar
from drake_adaptive.systems._parameters import Tunable
from drake_adaptive.systems._ports import port_accessor


@dataclasses.dataclass
class WheelTunables:
    """:class:`WheelSpeedDrive`'s abstract parameter (see
    :mod:`drake_adaptive.systems._parameters`): r (m), the speed bound
    v_max (m/s) and the forward sign of each wheel. The damping is the
    plant's (its actuators' gains), not the drive's."""

    wheel_radius: float
    v_max: float
    signs: tuple


class _WheelRules:
    """What the drive reads of its :class:`WheelTunables` (the drive's
    twin: a drive cannot be built twice, it sets the plant's gains). The
    same for every scalar type: three constants."""

    def __init__(self, tunables: WheelTunables):
        problems = [(name, message) for name, value in (
            ("wheel_radius", tunables.wheel_radius),
            ("v_max", tunables.v_max))
            for message in [number_problem(value, POSITIVE)] if message]
        raise_problems(problems, "WheelSpeedDrive")
        self._radius = float(tunables.wheel_radius)
        self._v_max = float(tunables.v_max)
        self._signs = [float(tunables.signs[0]), float(tunables.signs[1])]


@TemplateSystem.define("WheelSpeedDrive_")
def WheelSpeedDrive_(T):

    class Impl(LeafSystem_[T], Tunable):
        """Holds the controller's wheel speeds over each planner period and
        hands them to the wheel actuators' PD controllers (p = 0: a
        velocity loop) as desired joint rates.

        .. pydrake_system::

            name: WheelSpeedDrive
            input_ports:
            - wheel_velocities
            - state
            output_ports:
            - desired_state
            - applied_wheel_velocities

        - ``wheel_velocities`` [v_r, v_l] (m/s): the controller's linear
          wheel speeds, each clipped to ±``v_max`` (as
          ``DifferentialDrivePlant`` clips them).
        - ``state``: the plant's ``state`` output [q; v] (for the encoders).
        - ``desired_state``: for the plant's ``desired_state`` input of the
          robot's model instance: [q_d; v_d] of its PD-controlled
          actuators, in actuator order; the wheels' v_d = ±v/r (the sign
          that drives the robot forward), every q_d and the other
          actuators' v_d zero.
        - ``applied_wheel_velocities`` [v_r, v_l] (m/s): the wheels'
          measured rates times r, signed as the commands (what encoders
          would read).

        **Choice (the hold).** With ``hold`` (the default) the commands are
        sampled once per ``period`` (the planner's) into state, which is
        also the output: a zero-order hold built in. Without it the
        controller's output — direct feedthrough from a pose that moves
        every plant step (1 ms) — is re-evaluated at every step, and the
        robot, re-steered 100 times per planner step towards a reference
        meant for the whole period, crawls (sampled at every plant step it
        stopped well short of fig. 7's goal, several times slower:
        ``docs/multibody.md``, Choices). Being state,
        the held output costs no Python call per plant step either.
        ``hold=False`` gives that straight-through drive (``desired_state``
        then feeds through from ``wheel_velocities``), for a caller who
        puts a hold or motor model of their own in front.

        **Choice (the velocity loop).** The plant's own PD actuation (p =
        0, d > 0: the model's ``<drake:controller_gains>``, or
        ``PdControllerGains(p=0, d=drive.damping)`` set here on the two
        wheel actuators when ``drive`` is given, and only then: a plant
        whose wheel actuator has no velocity gain is refused, naming it)
        rather than a torque law in Python: the discrete solver treats it
        implicitly, so any damping is stable at the plant's step and the
        plant step runs no Python. It needs a discrete plant
        (``time_step`` > 0).

        r, v_max and the signs are the defaults of the drive's abstract
        parameter (a :class:`WheelTunables`).

        Instantiated for float (``WheelSpeedDrive``), AutoDiffXd and
        Expression (``ToAutoDiffXd()``, ``ToSymbolic()``), as the plant it
        drives is. The float constructor reads the plant (the wheel
        actuators' slots and rates) and, given ``drive``, sets the wheels'
        PD gains; a converted copy keeps what it read (and the tunables'
        defaults) and touches no plant. The clip to ±v_max takes the
        active branch's derivative under AutoDiffXd and stays
        ``min``/``max`` under Expression.
        """

        get_wheel_velocities_input_port = port_accessor("_command_input")
        get_state_input_port = port_accessor("_state_input")
        get_desired_state_output_port = port_accessor("_desired_output")
        get_applied_wheel_velocities_output_port = port_accessor(
            "_applied_output")

        def _construct(self, *, plant, model_instance, right_joint,
                       left_joint, wheel_radius: float, v_max: float,
                       period: float, signs=(1.0, 1.0),
                       drive: WheelDriveParams = None, hold: bool = True,
                       converter=None):
            LeafSystem_[T].__init__(self, converter=converter)
            check_instance("WheelSpeedDrive", "drive", drive,
                           WheelDriveParams, "a WheelDriveParams")
            drive = None if drive is None else frozen_copy(drive)
            problems = [] if drive is None else drive.problems()
            for name, value in (("wheel_radius", wheel_radius),
                                ("v_max", v_max), ("period", period)):
                message = number_problem(value, POSITIVE)
                if message:
                    problems.append((name, message))
            raise_problems(problems, "WheelSpeedDrive")
            hold = check_bool("WheelSpeedDrive", "hold", hold)
            if plant.time_step() <= 0.0:
                raise ValueError("WheelSpeedDrive: the plant must be "
                                 "discrete (time_step > 0): the wheels' PD "
                                 "actuation is a discrete-solver feature")
            actuators = [plant.get_joint_actuator(i) for i in
                         plant.GetJointActuatorIndices(model_instance)]
            slots = []
            for joint in (right_joint, left_joint):
                found = [k for k, a in enumerate(actuators)
                         if a.joint().index() == joint.index()]
                if not found:
                    raise ValueError(
                        f"WheelSpeedDrive: joint {joint.name()!r} has no "
                        "actuator in the robot's model instance (give it "
                        "one, e.g. a non-zero <effort> limit in SDFormat)")
                slots.append(found[0])
                actuator = actuators[found[0]]
                if drive is not None:
                    actuator.set_controller_gains(
                        PdControllerGains(p=0.0, d=float(drive.damping)))
                elif not (actuator.has_controller()
                          and actuator.get_controller_gains().d > 0.0):
                    # Choice: the caller's plant is changed only on request.
                    raise ValueError(
                        f"WheelSpeedDrive: actuator {actuator.name()!r} has "
                        "no velocity gain (PD gain d > 0): give drive="
                        "WheelDriveParams(damping=...) to set it, or "
                        "declare <drake:controller_gains p=\"0\" d=\"...\"/> "
                        "in the model")
            if drive is None:
                # The damping in effect: the model's (the right wheel's).
                drive = WheelDriveParams(damping=float(
                    actuators[slots[0]].get_controller_gains().d))
            self._declare(
                count=len(actuators), slots=slots,
                rates=[joint.velocity_start() + plant.num_positions()
                       for joint in (right_joint, left_joint)],
                signs=signs, radius=wheel_radius, v_max=v_max,
                period=period, drive=drive,
                states=plant.num_multibody_states(), hold=hold)

        def _construct_copy(self, other, converter=None):
            LeafSystem_[T].__init__(self, converter=converter)
            # The tunables' defaults are the constructor's values.
            wheel = other._tunables_default
            self._declare(count=other._count, slots=other._slots,
                          rates=other._rates, signs=wheel.signs,
                          radius=wheel.wheel_radius, v_max=wheel.v_max,
                          period=other._period, drive=other._drive,
                          states=other._states, hold=other._hold)

        def _declare(self, *, count, slots, rates, signs, radius, v_max,
                     period, drive, states, hold):
            self._count, self._slots, self._rates = count, list(slots), list(
                rates)
            self._signs = [float(signs[0]), float(signs[1])]
            self._radius, self._v_max = float(radius), float(v_max)
            self._period, self._drive, self._states = (
                float(period), drive, int(states))
            self._hold = hold
            self._declare_tunables(WheelTunables(
                wheel_radius=self._radius, v_max=self._v_max,
                signs=tuple(self._signs)), _WheelRules)
            self._command_input = self.DeclareVectorInputPort(
                "wheel_velocities", 2)
            self._state_input = self.DeclareVectorInputPort("state", states)
            sample = self._sample if T == float else self._sample_generic
            if not hold:
                # Straight through: the desired rates follow the command
                # at every plant step.
                self._desired_output = self.DeclareVectorOutputPort(
                    "desired_state", 2 * count,
                    lambda context, output: output.SetFromVector(
                        self._desired_rates(context, sample)),
                    prerequisites_of_calc={
                        self.input_port_ticket(
                            self._command_input.get_index()),
                        self.tunables_ticket()})
            else:
                self._desired = self.DeclareDiscreteState(2 * count)
                self._desired_output = self.DeclareStateOutputPort(
                    "desired_state", self._desired)
            self._applied_output = self.DeclareVectorOutputPort(
                "applied_wheel_velocities", 2, self._calc_applied,
                prerequisites_of_calc={
                    self.input_port_ticket(self._state_input.get_index()),
                    self.tunables_ticket()})
            if hold:
                self.DeclarePeriodicDiscreteUpdateEvent(
                    period_sec=self._period, offset_sec=0.0,
                    update=lambda context, state: state.set_value(
                        self._desired, self._desired_rates(context,
                                                           sample)))

        drive = copied_property(
            "_drive", "A copy of the drive's parameters (WheelDriveParams): "
            "the damping given, or the model's.")

        @property
        def hold(self) -> bool:
            """Whether the command is held over each period."""
            return self._hold

        def _desired_rates(self, context, sample):
            return sample(self._twin(context),
                          self._command_input.Eval(context))

        def _sample(self, rules, command):
            desired = np.zeros(2 * self._count)
            v_max = rules._v_max
            for slot, sign, v in zip(self._slots, rules._signs,
                                     command.tolist()):
                desired[self._count + slot] = sign * min(
                    max(v, -v_max), v_max) / rules._radius
            return desired

        def _sample_generic(self, rules, command):
            m = _scalar.ops(T)
            desired = np.zeros(2 * self._count) * command[0]
            for slot, sign, v in zip(self._slots, rules._signs, command):
                desired[self._count + slot] = sign * m.min(
                    m.max(v, -rules._v_max), rules._v_max) / rules._radius
            return desired

        def _calc_applied(self, context, output):
            x = self._state_input.Eval(context)
            rules = self._twin(context)
            output.SetFromVector(np.array(
                [sign * x[k] * rules._radius
                 for k, sign in zip(self._rates, rules._signs)],
                dtype=_scalar.dtype(T)))

    return Impl


WheelSpeedDrive = WheelSpeedDrive_[None]
"""The float instantiation of :class:`WheelSpeedDrive_`."""
