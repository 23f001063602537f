"""The shell every planner of the registry shares: its ports, its
parameters, its memory in the Context and the part of each period that
does not depend on the planner (reading the inputs, the goal-reached
latch).

A planner here is a function of its ports only: the pose estimate, the
ring's ranges and the object position. It never sees the obstacle map.
Its per-run memory lives in the Context as one abstract state value that
each update replaces (the value a step was given is never changed), so
that a context cloned for another run or thread shares nothing that
changes.
"""

import dataclasses
import math
import typing

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus, LeafSystem

from drake_adaptive.mode import Mode
from drake_adaptive.params import (
    PlannerParams, RobotParams, SonarParams, checked_params, copied_property,
    raise_problems, safety_distance_problems)
from drake_adaptive.systems import _twins
from drake_adaptive.systems._parameters import Shared, Tunable
from drake_adaptive.systems._ports import port_accessor

BAD_INPUT_PREFIX = "planner: "
"""Starts the message with which a planner stops a run on an input it
cannot use (a pose or goal that is not finite)."""


def distance_to_object(pose, goal) -> float:
    """d_ro, eq. (3)."""
    return math.hypot(pose[0] - goal[0], pose[1] - goal[1])


def clean_ranges(ranges, max_range: float) -> list[float]:
    """Sonar readings as the rules expect them, each in [0, d_e].

    **Choice (bad readings).** A reading that is NaN tells nothing: it counts
    as no echo (d_e), as a sonar that hears nothing reports. A negative one
    (-inf included) is clamped to 0, an echo at the body edge: the obstacle
    is as near as can be. One beyond d_e (+inf included) is clamped to d_e,
    no echo. The rules downstream then see only readings a sonar can give,
    and every output stays finite."""
    # min(max(r, 0.0), max_range) written out (the same value, -0.0
    # included): it runs on every step, twice for extended.
    return [max_range if r != r else (
        0.0 if r < 0.0 else (max_range if r > max_range else r))
        for r in map(float, ranges)]


_GOAL_REACHED = float(Mode.GOAL_REACHED)


@dataclasses.dataclass
class PlannerTunables:
    """A planner's abstract parameter (see
    :mod:`drake_adaptive.systems._parameters`): its constructor's
    arguments. ``robot`` is None for a planner built without one."""

    params: PlannerParams
    sonar: SonarParams
    robot: typing.Optional[RobotParams] = None


def _with_shared(memory, mode: Mode, goal: tuple):
    """``memory`` with the fields every planner's memory shares, ``mode``
    and ``goal``, set: itself when they are already, else a copy (a step
    never changes the memory it was given). A memory without the two
    fields (a planner of the caller's own) is returned as it is."""
    fields = getattr(memory, "__dict__", None)
    if fields is None or "mode" not in fields or "goal" not in fields:
        return memory
    if memory.mode is mode and memory.goal == goal:
        return memory
    new = object.__new__(type(memory))
    new.__dict__.update(memory.__dict__)
    new.__dict__.update(mode=Mode(mode), goal=goal)
    return new


class SonarPlanner(LeafSystem, Tunable):
    """Base of the registry's planners (not registered itself).

    .. pydrake_system::

        name: SonarPlanner
        input_ports: [pose, ranges, goal]
        output_ports: [reference, mode]

    - ``pose`` [u, v, θ] (m, m, rad): the robot's estimate of its own pose
      (odometry), world frame, θ CCW.
    - ``ranges`` [d_s1 .. d_sn] (m), one per sensor of ``sonar`` (n =
      ``len(sonar.angles_deg)``, 8 for the paper's ring): readings from the
      body edge in the ring's order, each in [0, d_e]; d_e means no echo.
      Readings outside are clamped into [0, d_e] and NaN counts as no echo (see
      :func:`clean_ranges`) before the planner's step sees them.
    - ``goal`` [u_o, v_o] (m): the object position.
    - ``reference`` [u_d, v_d] (m): the next desired position; the present
      position during a turn in place and once the goal is reached.
    - ``mode`` [m]: the integer value of :class:`Mode` for this period.

    A subclass gives :meth:`initial_memory` and :meth:`step`; the base
    does the rest of each period:

    - One periodic unrestricted update every ``params.dt`` (so that systems
      updating at the same instant with discrete updates, such as the
      controller, already see this period's reference), reading the inputs
      as they stand at that instant. The same update is declared as a
      forced unrestricted update, so a test can step the planner alone:
      fix its inputs, then ``planner.ExecuteForcedEvents(context)`` (or
      ``CalcForcedUnrestrictedUpdate(context, state)`` to compute the step
      without applying it).
    - A ``pose`` or ``goal`` that is not finite stops the run (the update
      returns ``EventStatus.ReachedTermination`` with a message starting
      with ``BAD_INPUT_PREFIX``), the state, and so the outputs, left as
      they were.
    - **The goal-reached latch.** Once d_ro (eq. 3) is within
      ``params.goal_tolerance``, the mode is ``GOAL_REACHED`` and the
      reference the present position, from then on, without a step: the
      robot stands, whatever its sonars see.
    - **Choice (a moving goal).** The state holds the goal the memory was
      built for. When ``goal`` moves farther than
      ``params.goal_change_tolerance`` from it, the planner starts afresh
      from :meth:`initial_memory`, the latch released: hit points, running
      minima and latches of the old goal say nothing of the new (the
      paper's running minimum would block situation 1 for ever, and the
      latch would keep the robot standing). Smaller moves keep the memory,
      while every step heads for the goal as it is.

    The parameters are checked (``ValueError`` naming the field) and copied
    at construction; ``params`` and ``sonar`` hand out copies. They are
    also the defaults of the planner's one abstract parameter, a
    :class:`PlannerTunables` (``get_tunables``, ``set_tunables``): a
    context may run other values, except ``params.dt`` (the period) and
    the sonar count (the port's size), which are the system's shape.
    """

    get_pose_input_port = port_accessor("_pose_input")
    get_ranges_input_port = port_accessor("_ranges_input")
    get_goal_input_port = port_accessor("_goal_input")
    get_reference_output_port = port_accessor("_reference_output")
    get_mode_output_port = port_accessor("_mode_output")

    def __init__(self, *, params: PlannerParams = None,
                 sonar: SonarParams = None, robot: RobotParams = None):
        # Converts to the float-valued twin of systems/_twins.py.
        super().__init__(_twins.twin_converter(_twins.planner_twin))
        name = type(self).__name__
        params = checked_params(name, "params", params, PlannerParams)
        sonar = checked_params(name, "sonar", sonar, SonarParams)
        raise_problems(type(self).ring_problems(sonar), name)
        raise_problems(params.problems() + sonar.problems()
                       + safety_distance_problems(params, sonar), name)
        self._params, self._sonar = params, sonar
        # Read by the planners that pace themselves by the robot (checked
        # there); kept for every planner, as its constructor was given.
        self._robot = None if robot is None else checked_params(
            name, "robot", robot, RobotParams)
        self._declare_tunables(PlannerTunables(
            params=params, sonar=sonar, robot=self._robot), self._rebuilt)
        self._pose_input = self.DeclareVectorInputPort("pose", 3)
        self._ranges_input = self.DeclareVectorInputPort(
            "ranges", len(sonar.angles_deg))
        self._goal_input = self.DeclareVectorInputPort("goal", 2)
        self._reference_state = self.DeclareDiscreteState(2)
        self._mode_state = self.DeclareDiscreteState(
            [float(Mode.MOTION_TRACKING)])
        # The memory is held copied as itself: Drake copies an abstract
        # state value twice per step, a Python one by copy.deepcopy (for
        # extended's memory a walk of some 30 objects every step), and the
        # memory is immutable by this module's contract (a step returns a
        # new one), so a context cloned for another run shares nothing
        # that changes.
        self._memory_state = self.DeclareAbstractState(
            AbstractValue.Make(Shared(self.initial_memory())))
        # The goal the memory was built for (NaN before the first step).
        self._memory_goal_state = self.DeclareDiscreteState(
            [math.nan, math.nan])
        self._reference_output = self.DeclareStateOutputPort(
            "reference", self._reference_state)
        self._mode_output = self.DeclareStateOutputPort(
            "mode", self._mode_state)
        self.DeclarePeriodicUnrestrictedUpdateEvent(
            period_sec=self._params.dt, offset_sec=0.0, update=self._update)
        self.DeclareForcedUnrestrictedUpdateEvent(self._update)

    params = copied_property(
        "_params", "A copy of the planner's parameters (PlannerParams).")

    sonar = copied_property("_sonar", "A copy of the sonar parameters the "
                            "planner reads ranges with (SonarParams).")

    def _rebuilt(self, tunables: PlannerTunables):
        """This planner's class built from ``tunables`` (the twin a
        context with them runs)."""
        if tunables.params.dt != self._params.dt:
            raise ValueError(
                f"{type(self).__name__}: params.dt is the planner's period, "
                f"fixed when it was built ({self._params.dt:g} s); build "
                f"another planner for {tunables.params.dt!r} s")
        if len(tunables.sonar.angles_deg) != len(self._sonar.angles_deg):
            raise ValueError(
                f"{type(self).__name__}: sonar.angles_deg: the ranges port "
                f"was built for {len(self._sonar.angles_deg)} sonars; build "
                "another planner for another count")
        extra = {} if tunables.robot is None else {"robot": tunables.robot}
        return type(self)(params=tunables.params, sonar=tunables.sonar,
                          **extra)

    @classmethod
    def ring_problems(cls, sonar: SonarParams, prefix: str = "sonar"):
        """What keeps this planner from reading ``sonar``'s ring, as
        (field, message) pairs; none: it reads a ring of any length."""
        return []

    def initial_memory(self):
        """The memory at the start of a run (an immutable value)."""
        raise NotImplementedError

    def step(self, memory, pose, ranges, goal):
        """One period before the goal is reached: returns (new memory,
        Mode, (u_d, v_d)). ``ranges`` are cleaned (:func:`clean_ranges`)."""
        raise NotImplementedError

    def memory(self, context):
        """The planner's memory as stored in ``context``."""
        return context.get_abstract_state(
            self._memory_state).get_value().value

    def memory_goal(self, context) -> tuple[float, float]:
        """The goal the memory in ``context`` was built for (NaN before the
        first step)."""
        return tuple(context.get_discrete_state(
            self._memory_goal_state).get_value().tolist())

    def _update(self, context, state):
        pose = self._pose_input.Eval(context).tolist()
        goal = self._goal_input.Eval(context).tolist()
        if not all(map(math.isfinite, pose + goal)):
            # No rule can place a reference from an unknown pose (or
            # towards an unknown object). The state (last reference and
            # mode) is kept, so the outputs stay finite, and the run stops
            # with the reason; ``simulate`` reports it as outcome "fault".
            port = "pose" if not all(map(math.isfinite, pose)) else "goal"
            values = pose if port == "pose" else goal
            return EventStatus.ReachedTermination(
                self, f"{BAD_INPUT_PREFIX}{port} input is not finite: "
                f"{values}")
        rules = self._twin(context)
        memory = self.memory(context)
        built_for = context.get_discrete_state(
            self._memory_goal_state).get_value().tolist()
        # A float against a float: against the IntEnum it took 5 us.
        reached = context.get_discrete_state(self._mode_state).GetAtIndex(
            0) == _GOAL_REACHED
        if not (math.hypot(goal[0] - built_for[0], goal[1] - built_for[1])
                <= rules._params.goal_change_tolerance):
            # First step (NaN) or a moved goal: start afresh for it.
            memory, built_for, reached = rules.initial_memory(), goal, False
        if reached or (distance_to_object(pose, goal)
                       <= rules._params.goal_tolerance):
            mode, reference = Mode.GOAL_REACHED, (pose[0], pose[1])
        else:
            memory, mode, reference = rules.step(
                memory, pose, clean_ranges(
                    self._ranges_input.Eval(context).tolist(),
                    rules._sonar.max_range), goal)
        memory = _with_shared(memory, mode, tuple(built_for))
        discrete = state.get_mutable_discrete_state()
        discrete.set_value(self._memory_goal_state, built_for)
        discrete.set_value(self._reference_state, reference)
        discrete.set_value(self._mode_state, (float(mode),))
        state.get_mutable_abstract_state(self._memory_state).set_value(
            Shared(memory))
        return EventStatus.Succeeded()
