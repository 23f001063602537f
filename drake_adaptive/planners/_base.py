"""What every planner of the registry shares: the ports and contract of
:class:`~drake_adaptive.planners.paper.AdaptivePathPlanner`.

A planner here is a function of its ports only: the pose estimate, the
eight sonar ranges and the object position. It never sees the obstacle map.
Its per-run memory lives in the Context as one abstract state value, an
immutable object that each update replaces (never mutates), so that a
context cloned for another run or thread shares nothing that changes.
"""

import math

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus, LeafSystem

from drake_adaptive.mode import Mode
from drake_adaptive.params import (
    PlannerParams, SonarParams, frozen_copy, raise_problems,
    safety_distance_problems, sonar_count_problems)
from drake_adaptive.planners.paper import BAD_INPUT_PREFIX


class SonarPlanner(LeafSystem):
    """Base of the registry's planners (not registered itself).

    .. pydrake_system::

        name: SonarPlanner
        input_ports:
        - pose
        - ranges
        - goal
        output_ports:
        - reference
        - mode

    Ports, units and the update are those of ``AdaptivePathPlanner``:
    ``pose`` [u, v, θ], ``ranges`` [d_s1 .. d_s8] from the body edge in the
    paper's order (d_e = no echo), ``goal`` [u_o, v_o]; ``reference``
    [u_d, v_d] and ``mode`` (a :class:`Mode` value). One periodic
    unrestricted update every ``params.dt``. A pose or goal that is not
    finite ends the run with ``EventStatus.ReachedTermination`` and a
    message starting with ``BAD_INPUT_PREFIX``, as the paper's planner does.

    A subclass gives :meth:`initial_memory` and :meth:`step`.

    The contract of ``AdaptivePathPlanner`` holds for every subclass: the
    parameters are checked (``ValueError`` naming the field) and copied at
    construction, and ``params``/``sonar`` hand out copies; the step is
    also a forced unrestricted update (``ExecuteForcedEvents`` steps the
    planner alone); and when ``goal`` moves farther than
    ``params.goal_change_tolerance`` from the goal the memory was built
    for, the planner starts afresh from :meth:`initial_memory` (hit points,
    latches and running minima of the old goal say nothing of the new).
    """

    def __init__(self, *, params: PlannerParams = None,
                 sonar: SonarParams = None):
        super().__init__()
        params = frozen_copy(params or PlannerParams())
        sonar = frozen_copy(sonar or SonarParams())
        name = type(self).__name__
        raise_problems(sonar_count_problems(sonar),
                       f"{name} needs the paper's eight sonars")
        raise_problems(params.problems() + sonar.problems()
                       + safety_distance_problems(params, sonar), name)
        self._params, self._sonar = params, sonar
        self._pose_input = self.DeclareVectorInputPort("pose", 3)
        self._ranges_input = self.DeclareVectorInputPort("ranges", 8)
        self._goal_input = self.DeclareVectorInputPort("goal", 2)
        self._reference_state = self.DeclareDiscreteState(2)
        self._mode_state = self.DeclareDiscreteState(
            [float(Mode.MOTION_TRACKING)])
        self._memory_state = self.DeclareAbstractState(
            AbstractValue.Make(self.initial_memory()))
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

    @property
    def params(self) -> PlannerParams:
        """A copy of the planner's parameters."""
        return frozen_copy(self._params)

    @property
    def sonar(self) -> SonarParams:
        """A copy of the sonar parameters the planner reads ranges with."""
        return frozen_copy(self._sonar)

    def get_pose_input_port(self):
        return self._pose_input

    def get_ranges_input_port(self):
        return self._ranges_input

    def get_goal_input_port(self):
        return self._goal_input

    def get_reference_output_port(self):
        return self._reference_output

    def get_mode_output_port(self):
        return self._mode_output

    def initial_memory(self):
        """The memory at the start of a run (an immutable value)."""
        raise NotImplementedError

    def step(self, memory, pose, ranges, goal):
        """One period: returns (new memory, Mode, (u_d, v_d))."""
        raise NotImplementedError

    def memory(self, context):
        """The planner's memory as stored in ``context``."""
        return context.get_abstract_state(self._memory_state).get_value()

    def memory_goal(self, context) -> tuple[float, float]:
        """The goal the memory in ``context`` was built for (NaN before the
        first step), as ``AdaptivePathPlanner.memory_goal``."""
        u_o, v_o = context.get_discrete_state(
            self._memory_goal_state).get_value().tolist()
        return (u_o, v_o)

    def _update(self, context, state):
        pose = self._pose_input.Eval(context).tolist()
        goal = self._goal_input.Eval(context).tolist()
        if not all(map(math.isfinite, pose + goal)):
            port = "pose" if not all(map(math.isfinite, pose)) else "goal"
            values = pose if port == "pose" else goal
            return EventStatus.ReachedTermination(
                self, f"{BAD_INPUT_PREFIX}{port} input is not finite: "
                f"{values}")
        memory = self.memory(context)
        built_for = context.get_discrete_state(
            self._memory_goal_state).get_value()
        if not (math.hypot(goal[0] - built_for[0], goal[1] - built_for[1])
                <= self._params.goal_change_tolerance):
            # First step (NaN) or a moved goal: start afresh for it.
            memory = self.initial_memory()
            built_for = goal
        memory, mode, reference = self.step(
            memory, pose, self._ranges_input.Eval(context).tolist(), goal)
        discrete = state.get_mutable_discrete_state()
        discrete.set_value(self._memory_goal_state, list(built_for))
        discrete.set_value(self._reference_state, reference)
        discrete.set_value(self._mode_state, (float(mode),))
        state.get_mutable_abstract_state(self._memory_state).set_value(memory)
        return EventStatus.Succeeded()
