"""A robot's goal: a parameter of the Context, or an input the caller
connects, refused when it is missing or not finite."""

import math

import numpy as np
from pydrake.systems.framework import (
    BasicVector_, LeafSystem_, NumericParameterIndex)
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


def _checked_output(robot, goal, output):
    """Writes ``goal`` to ``output`` once it is known to be finite (a
    symbolic goal is not checked)."""
    if all(_scalar.is_number(x) for x in goal):
        problem = goal_problem(robot, [_scalar.value(x) for x in goal])
        if problem:
            raise ValueError(problem)
    output.SetFromVector(goal)


@TemplateSystem.define("RobotGoal_")
def RobotGoal_(T):

    class Impl(LeafSystem_[T]):
        """A robot's fixed goal, a numeric parameter of the Context.

        .. pydrake_system::

            name: RobotGoal
            output_ports:
            - goal

        - ``goal`` [u_o, v_o] (m): the parameter (default ``goal``; set
          another with :meth:`set_goal`).

        **Choice (a goal is finite).** A goal that is not two finite
        numbers raises a ``ValueError`` naming the robot and the value:
        at once from the constructor and :meth:`set_goal`, and at run
        time from the output (a parameter changed by hand). Instantiated
        for float, AutoDiffXd and Expression.
        """

        get_goal_output_port = port_accessor("_goal_output")

        def _construct(self, *, robot: str = "", goal, converter=None):
            LeafSystem_[T].__init__(self, converter=converter)
            problem = goal_problem(robot, goal)
            if problem:
                raise ValueError(problem)
            self._robot = robot
            self._goal = [float(x) for x in goal]
            self._goal_parameter = self.DeclareNumericParameter(
                BasicVector_[T](self._goal))
            # Computed again only when the parameter changes: with every
            # source as its prerequisite (the default) the goal was worked
            # out and checked anew at every tick of a run.
            self._goal_output = self.DeclareVectorOutputPort(
                "goal", 2, self._calc_goal, prerequisites_of_calc={
                    self.numeric_parameter_ticket(
                        NumericParameterIndex(self._goal_parameter))})

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, robot=other._robot, goal=other._goal,
                            converter=converter)

        def set_goal(self, context, goal) -> None:
            """Sets the goal [u_o, v_o] (m) in this system's ``context``
            (``ValueError`` naming the robot and the value unless two
            finite numbers)."""
            problem = goal_problem(self._robot, goal)
            if problem:
                raise ValueError(problem)
            context.get_mutable_numeric_parameter(
                self._goal_parameter).SetFromVector(
                    np.array([float(x) for x in goal]))

        def _calc_goal(self, context, output):
            _checked_output(self._robot, context.get_numeric_parameter(
                self._goal_parameter).CopyToVector(), output)

    return Impl


@TemplateSystem.define("GoalInput_")
def GoalInput_(T):

    class Impl(LeafSystem_[T]):
        """A robot's goal from a signal the caller connects, checked.

        .. pydrake_system::

            name: GoalInput
            input_ports:
            - goal
            output_ports:
            - goal

        - ``goal`` (input) [u_o, v_o] (m): the caller's goal signal.
        - ``goal`` (output) [u_o, v_o] (m): the same.

        **Choice (a goal is required).** An unconnected input is not the
        origin (a default of zeros would send a robot told nothing to
        (0, 0)): evaluating the output then raises a ``ValueError``
        naming the robot and the port; a goal that is not finite raises
        one naming the robot and the value. Instantiated for float,
        AutoDiffXd and Expression.
        """

        get_goal_input_port = port_accessor("_goal_input")
        get_goal_output_port = port_accessor("_goal_output")

        def _construct(self, *, robot: str = "", converter=None):
            LeafSystem_[T].__init__(self, converter=converter)
            self._robot = robot
            self._goal_input = self.DeclareVectorInputPort("goal", 2)
            self._goal_output = self.DeclareVectorOutputPort(
                "goal", 2, self._calc_goal, prerequisites_of_calc={
                    self.input_port_ticket(self._goal_input.get_index())})

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, robot=other._robot, converter=converter)

        def set_goal(self, context, goal) -> None:
            raise ValueError(
                f"robot {self._robot!r}: its goal is an input (built with "
                "goal=None): set the goal in what feeds it")

        def _calc_goal(self, context, output):
            if not self._goal_input.HasValue(context):
                raise ValueError(
                    f"robot {self._robot!r}: its goal input port is not "
                    "connected: give add_adaptive_robot(..., goal=[u, v]) "
                    "or connect robot.goal")
            _checked_output(self._robot, self._goal_input.Eval(context),
                            output)

    return Impl


RobotGoal = RobotGoal_[None]
"""The float instantiation of :class:`RobotGoal_`."""

GoalInput = GoalInput_[None]
"""The float instantiation of :class:`GoalInput_`."""
