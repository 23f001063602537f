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
    ControllerParams, PlannerParams, RobotParams, raise_problems)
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
    controller = controller or ControllerParams()
    point = [("pose", pose, 3), ("reference", reference, 2),
             ("integrals", integrals, 2), ("applied", applied, 2)]
    problems = []
    for name, values, n in point:
        values = np.asarray(values, dtype=float).ravel()
        if values.shape != (n,) or not np.isfinite(values).all():
            problems.append((name, f"expected {n} finite numbers, got "
                             f"{values.tolist()}"))
    raise_problems(problems, "linearize_tracking_loop")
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

