"""A robot's goal: a parameter of the Context, or an input the caller
connects, refused when it is missing or not finite."""

import math

import numpy as np
from pydrake.systems.framework import BasicVector_, LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from drake_adaptive.systems import _scalar
from drake_adaptive.systems._ports import port_accessor


def goal_problem(robot: str, goal) -> str:
    """Why ``goal`` is not a goal of robot ``robot`` (``""``: it is): two
    finite numbers."""
    who = f"robot {robot!r}" if robot else "the robot"
    try:
        values = [float(x) for x in goal]
    except (TypeError, ValueError):
        return (f"{who}: goal must be two numbers [u_o, v_o] (m), got "
                f"{goal!r}")
    if len(values) != 2:
        return (f"{who}: goal must be two numbers [u_o, v_o] (m), got "
                f"{len(values)}: {values}")
    if not all(map(math.isfinite, values)):
        return f"{who}: goal must be finite, got {values}"
    return ""


@TemplateSystem.define("RobotGoal_")
def RobotGoal_(T):

    class Impl(LeafSystem_[T]):
        """The goal a robot's planner reads.

        .. pydrake_system::

            name: RobotGoal
            input_ports:
            - goal (only without a fixed goal)
            output_ports:
            - goal

        - ``goal`` (input) [u_o, v_o] (m): the caller's goal signal, when
          the system is built without ``goal``.
        - ``goal`` (output) [u_o, v_o] (m): the input, or the system's
          numeric parameter (default ``goal``; ``set_goal`` in a context).

        **Choice (a goal is required).** An unconnected input is not the
        origin (Drake would read a default of zeros, and a robot told
        nothing would drive to (0, 0)): evaluating the output then raises
        a ``ValueError`` naming the robot and the port. A goal that is not
        two finite numbers raises one naming the robot and the value, at
        run time from the input and at once from ``goal`` or
        ``set_goal``. Instantiated for float, AutoDiffXd and Expression
        (a symbolic goal is not checked).
        """

        get_goal_input_port = port_accessor("_goal_input")
        get_goal_output_port = port_accessor("_goal_output")

        def _construct(self, *, robot: str = "", goal=None, converter=None):
            LeafSystem_[T].__init__(self, converter=converter)
            self._robot = robot
            self._goal = None
            self._goal_input = None
            if goal is None:
                self._goal_input = self.DeclareVectorInputPort("goal", 2)
            else:
                problem = goal_problem(robot, goal)
                if problem:
                    raise ValueError(problem)
                self._goal = [float(x) for x in goal]
                self._goal_parameter = self.DeclareNumericParameter(
                    BasicVector_[T](self._goal))
            self._goal_output = self.DeclareVectorOutputPort(
                "goal", 2, self._calc_goal)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, robot=other._robot, goal=other._goal,
                            converter=converter)

        @property
        def has_input(self) -> bool:
            """Whether the goal comes from the input (no fixed goal)."""
            return self._goal_input is not None

        def set_goal(self, context, goal) -> None:
            """Sets the goal [u_o, v_o] (m) in this system's ``context``
            (``ValueError`` naming the robot and the value unless two
            finite numbers; a goal fed by the input cannot be set)."""
            if self._goal_input is not None:
                raise ValueError(
                    f"robot {self._robot!r}: its goal is an input (built "
                    "with goal=None): set the goal in what feeds it")
            problem = goal_problem(self._robot, goal)
            if problem:
                raise ValueError(problem)
            context.get_mutable_numeric_parameter(
                self._goal_parameter).SetFromVector(
                    np.array([float(x) for x in goal]))

        def _calc_goal(self, context, output):
            if self._goal_input is None:
                goal = context.get_numeric_parameter(
                    self._goal_parameter).CopyToVector()
            elif not self._goal_input.HasValue(context):
                raise ValueError(
                    f"robot {self._robot!r}: its goal input port is not "
                    "connected: give add_adaptive_robot(..., goal=[u, v]) "
                    "or connect robot.goal")
            else:
                goal = self._goal_input.Eval(context)
            if all(_scalar.is_number(x) for x in goal):
                problem = goal_problem(self._robot, [
                    _scalar.value(x) for x in goal])
                if problem:
                    raise ValueError(problem)
            output.SetFromVector(goal)

    return Impl


RobotGoal = RobotGoal_[None]
"""The float instantiation of :class:`RobotGoal_`."""
