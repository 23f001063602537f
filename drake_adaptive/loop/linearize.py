"""The closed tracking loop (plant + PI controller) linearized as a
discrete map.

``pydrake.systems.primitives.Linearize`` takes the plant alone and the
controller alone (each has one discrete state group), but not the two wired
together: Drake 1.51 refuses a discrete system with more than one state
group, and a diagram of two discrete subsystems has two. This module
composes the two systems' AutoDiffXd updates by hand instead.
"""

import typing

import numpy as np
from pydrake.autodiffutils import (
    AutoDiffXd, ExtractGradient, ExtractValue, InitializeAutoDiff)

from drake_adaptive.mode import Mode
from drake_adaptive.params import (
    POSITIVE, ControllerParams, PlannerParams, RobotParams, argument_error,
    checked_params, is_real, is_sequence, number_problem, raise_problems)
from drake_adaptive.systems.controller import PIController
from drake_adaptive.systems.plant import DifferentialDrivePlant

STATE_NAMES = ("u", "v", "theta", "v_r", "v_l", "integral_e_x",
               "integral_alpha")
"""The closed loop's state x, in order: the plant's pose (m, m, rad) and
applied wheel speeds (m/s), then the controller's integrals of the
along-track error (m·s) and of the heading error (rad·s)."""

INPUT_NAMES = ("u_d", "v_d")
"""The closed loop's input: the planner's reference (m)."""


class ClosedLoopLinearization(typing.NamedTuple):
    """x[n+1] ≈ x⁺ + A (x[n] - x) + B (r[n] - r) about the point (x, r):
    ``A`` is 7×7 over :data:`STATE_NAMES`, ``B`` 7×2 over
    :data:`INPUT_NAMES`; ``x_next`` is x⁺, the map's value at the point."""

    A: np.ndarray
    B: np.ndarray
    x_next: np.ndarray


def linearize_tracking_loop(
        *, pose, reference, mode: Mode = Mode.MOTION_TRACKING,
        integrals=(0.0, 0.0), applied=(0.0, 0.0), robot: RobotParams = None,
        controller: ControllerParams = None, planner: PlannerParams = None
        ) -> ClosedLoopLinearization:
    """The Jacobians of one period of the loop plant + controller, with the
    controller in ``mode`` (held: the planner is not part of the map) and
    the reference an input, at state (``pose``, ``applied``, ``integrals``)
    and input ``reference``.

    One period is what a Simulator does at a tick: the controller's output
    (direct feedthrough from the pose, the reference and its integrals)
    drives the plant over ``controller.period``, and the integrals step
    with the errors at the tick. Both run at ``controller.period`` (the
    plant is built with it). The derivatives are exact (AutoDiffXd),
    those of the active branch where the law is not smooth (a clipped
    wheel, a reference behind the robot: see :class:`PIController`).
    Raises ``ValueError`` for bad parameters or a point that is not finite.
    """
    owner = "linearize_tracking_loop"
    controller = checked_params(owner, "controller", controller,
                                ControllerParams)
    # Type checks only: the systems below keep their own copies.
    for argument, value, kind in (("robot", robot, RobotParams),
                                  ("planner", planner, PlannerParams)):
        checked_params(owner, argument, value, kind)
    point = [("pose", pose, 3), ("reference", reference, 2),
             ("integrals", integrals, 2), ("applied", applied, 2)]
    problems = []
    for name, values, n in point:
        if not is_sequence(values) or not all(map(is_real, values)):
            raise argument_error("linearize_tracking_loop", name,
                                 f"{n} finite numbers", values)
        values = np.asarray(values, dtype=float).ravel()
        if values.shape != (n,) or not np.isfinite(values).all():
            problems.append((name, f"expected {n} finite numbers, got "
                             f"{values.tolist()}"))
    raise_problems(problems, "linearize_tracking_loop")
    if not isinstance(mode, Mode) and not (
            isinstance(mode, int) and not isinstance(mode, bool)
            and mode in set(map(int, Mode))):
        raise argument_error("linearize_tracking_loop", "mode", "a Mode",
                             mode)
    plant = DifferentialDrivePlant(
        robot=robot, period=controller.period,
        initial_pose=tuple(pose)).ToAutoDiffXd()
    pi = PIController(controller=controller, robot=robot,
                      planner=planner).ToAutoDiffXd()
    x = np.concatenate([np.asarray(pose, float), np.asarray(applied, float),
                        np.asarray(integrals, float)])
    r = np.asarray(reference, dtype=float)
    seeded = InitializeAutoDiff(np.concatenate([x, r])).ravel()
    xs, rs = seeded[:7], seeded[7:]

    pi_context = pi.CreateDefaultContext()
    pi.get_pose_input_port().FixValue(pi_context, xs[:3])
    pi.get_reference_input_port().FixValue(pi_context, rs)
    pi.get_mode_input_port().FixValue(pi_context, np.array(
        [AutoDiffXd(float(int(mode)), np.zeros(9))]))
    pi_context.SetDiscreteState(0, xs[5:])
    wheels = pi.get_wheel_velocities_output_port().Eval(pi_context)
    integrals_next = pi.EvalUniquePeriodicDiscreteUpdate(
        pi_context).get_vector(0).CopyToVector()

    plant_context = plant.CreateDefaultContext()
    plant_context.SetDiscreteState(0, xs[:5])
    plant.get_wheel_velocities_input_port().FixValue(plant_context, wheels)
    plant_next = plant.EvalUniquePeriodicDiscreteUpdate(
        plant_context).get_vector(0).CopyToVector()

    x_next = np.concatenate([plant_next, integrals_next])
    jacobian = ExtractGradient(x_next)
    return ClosedLoopLinearization(
        A=jacobian[:, :7], B=jacobian[:, 7:],
        x_next=ExtractValue(x_next).ravel())



class PeriodLinearization(typing.NamedTuple):
    """x[n+1] ≈ x⁺ + A (x[n] - x) + B (u[n] - u) over one period of a
    diagram: x is every discrete state group of the context, concatenated
    in group order (:func:`discrete_state_vector`), u the value fixed on
    the given input port."""

    A: np.ndarray
    B: np.ndarray
    x_next: np.ndarray


def discrete_state_vector(context) -> np.ndarray:
    """Every discrete state group of ``context``, concatenated in group
    order (the x of :class:`PeriodLinearization`)."""
    return np.concatenate([
        context.get_discrete_state(k).CopyToVector()
        for k in range(context.num_discrete_state_groups())])


def set_discrete_state_vector(context, x) -> None:
    """The inverse of :func:`discrete_state_vector`."""
    offset = 0
    for k in range(context.num_discrete_state_groups()):
        size = context.get_discrete_state(k).size()
        context.SetDiscreteState(k, x[offset:offset + size])
        offset += size


def converted_with_pd_gains(diagram):
    """``diagram.ToAutoDiffXd()``, with the PD gains of every
    MultibodyPlant's actuators set again on the converted plant: Drake
    1.51's scalar conversion leaves them out (the converted actuators
    have no controller, so a ``WheelSpeedDrive``'s desired rates would
    drive nothing)."""
    from pydrake.multibody.plant import MultibodyPlant
    converted = diagram.ToAutoDiffXd()
    for system in diagram.GetSystems():
        if not isinstance(system, MultibodyPlant):
            continue
        twin = converted.GetSubsystemByName(system.get_name())
        for index in system.GetJointActuatorIndices():
            actuator = system.get_joint_actuator(index)
            if actuator.has_controller() and not twin.get_joint_actuator(
                    index).has_controller():
                twin.get_joint_actuator(index).set_controller_gains(
                    actuator.get_controller_gains())
    return converted


def linearize_period(diagram, context, *, period: float, input_port,
                     value) -> PeriodLinearization:
    """The Jacobians of what a Simulator does to ``diagram`` over one
    ``period`` from ``context`` (its time, state and parameters), with
    ``value`` fixed on ``input_port`` (an input port of ``diagram``): the
    events due from the context's time up to, not including, the end of
    the period, as ``Simulator.AdvanceTo`` runs them.

    The recipe for a loop that Drake's ``Linearize`` refuses — a diagram
    with several discrete state groups at several rates, as a
    MultibodyPlant robot's tracking loop (the plant at its time step,
    the pose, drive and controller at the planner's period) — by an
    AutoDiffXd Simulator over the converted diagram
    (:func:`converted_with_pd_gains`), so every system in it must convert
    (``PlanarBodyPose``, ``WheelSpeedDrive``, ``PIController``, the
    plant). Drake differentiates a MultibodyPlant's point contact only
    between shapes its ``QueryObject`` supports under AutoDiffXd (a sphere
    on a half space; not a cylinder or a box, as the shipped robot's
    wheels are), and only without the lagged contact approximation (its
    abstract state does not pass from a float context): other plants
    raise Drake's error."""
    from pydrake.systems.analysis import Simulator_
    u = np.asarray(value, dtype=float).ravel()
    x = discrete_state_vector(context)
    problems = [(name, "must be finite") for name, v in (
        ("context", x), ("value", u)) if not np.isfinite(v).all()]
    message = number_problem(period, POSITIVE)
    if message:
        problems.append(("period", message))
    raise_problems(problems, "linearize_period")
    converted = converted_with_pd_gains(diagram)
    ad_context = converted.CreateDefaultContext()
    ad_context.SetTimeStateAndParametersFrom(context)
    seeded = InitializeAutoDiff(np.concatenate([x, u])).ravel()
    set_discrete_state_vector(ad_context, seeded[:len(x)])
    converted.get_input_port(input_port.get_index()).FixValue(
        ad_context, seeded[len(x):])
    simulator = Simulator_[AutoDiffXd](converted, ad_context)
    simulator.AdvanceTo(context.get_time() + float(period))
    x_next = discrete_state_vector(ad_context)
    jacobian = ExtractGradient(x_next)
    return PeriodLinearization(A=jacobian[:, :len(x)],
                               B=jacobian[:, len(x):],
                               x_next=ExtractValue(x_next).ravel())
