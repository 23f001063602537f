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
from drake_adaptive.params import PlannerParams, SonarParams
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
    """

    def __init__(self, *, params: PlannerParams = None,
                 sonar: SonarParams = None):
        super().__init__()
        self._params = params or PlannerParams()
        self._sonar = sonar or SonarParams()
        if len(self._sonar.angles_deg) != 8:
            raise ValueError(
                f"{type(self).__name__} needs the paper's eight sonars, got "
                f"{len(self._sonar.angles_deg)} angles")
        self._pose_input = self.DeclareVectorInputPort("pose", 3)
        self._ranges_input = self.DeclareVectorInputPort("ranges", 8)
        self._goal_input = self.DeclareVectorInputPort("goal", 2)
        self._reference_state = self.DeclareDiscreteState(2)
        self._mode_state = self.DeclareDiscreteState(
            [float(Mode.MOTION_TRACKING)])
        self._memory_state = self.DeclareAbstractState(
            AbstractValue.Make(self.initial_memory()))
        self._reference_output = self.DeclareStateOutputPort(
            "reference", self._reference_state)
        self._mode_output = self.DeclareStateOutputPort(
            "mode", self._mode_state)
        self.DeclarePeriodicUnrestrictedUpdateEvent(
            period_sec=self._params.dt, offset_sec=0.0, update=self._update)

    @property
    def params(self) -> PlannerParams:
        return self._params

    @property
    def sonar(self) -> SonarParams:
        return self._sonar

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

    def _update(self, context, state):
        pose = self._pose_input.Eval(context).tolist()
        goal = self._goal_input.Eval(context).tolist()
        if not all(map(math.isfinite, pose + goal)):
            port = "pose" if not all(map(math.isfinite, pose)) else "goal"
            values = pose if port == "pose" else goal
            return EventStatus.ReachedTermination(
                self, f"{BAD_INPUT_PREFIX}{port} input is not finite: "
                f"{values}")
        memory, mode, reference = self.step(
            self.memory(context), pose,
            self._ranges_input.Eval(context).tolist(), goal)
        discrete = state.get_mutable_discrete_state()
        discrete.set_value(self._reference_state, reference)
        discrete.set_value(self._mode_state, (float(mode),))
        state.get_mutable_abstract_state(self._memory_state).set_value(memory)
        return EventStatus.Succeeded()
