"""AutoDiffXd and Expression stand-ins for the systems whose arithmetic is
float by nature: the sonar rings (ray casts) and the planners (a hybrid
state machine of discrete decisions).

**Choice (the derivative is cut).** So that a whole robot's diagram
converts (``diagram.ToAutoDiffXd()``, ``ToSymbolic()``), each such system
converts to a *twin*: a system of the converted scalar type with the same
ports, state and events, whose every update runs the float system on the
values of its inputs and state and stores the result as constants. Its
outputs carry no derivative (and, under Expression, no variable): a
Jacobian taken through the converted diagram holds the planner's
reference and mode and the sonar's ranges for the period, as
:func:`~drake_adaptive.loop.linearize.linearize_tracking_loop` does by
taking the reference as an input. The values are the float system's, so
a converted diagram simulates the float run. A planner's derivative is
zero almost everywhere and undefined at its switches, and a symbolic form
would be a tree of branches over the whole history; a sonar's ranges do
depend smoothly on the pose between echoes, which this twin does not
report: differentiate the ring's geometry yourself if you need it.
"""

import functools

import numpy as np
from pydrake.autodiffutils import AutoDiffXd
from pydrake.common.value import AbstractValue
from pydrake.symbolic import Expression
from pydrake.systems.framework import (
    EventStatus, LeafSystem_, System_, ValueProducer)
from pydrake.systems.scalar_conversion import SystemScalarConverter

from drake_adaptive.systems import _scalar
from drake_adaptive.systems._parameters import Tunable, Shared

SCALARS = (AutoDiffXd, Expression)


def twin_converter(make, scalars=SCALARS) -> SystemScalarConverter:
    """A converter turning a float system into ``make(T, system)`` for T
    in ``scalars`` (AutoDiffXd and Expression)."""
    converter = SystemScalarConverter()
    for T in scalars:
        converter._AddConstructor[T, float](
            functools.partial(make, T))
    return converter


def _values(vector) -> np.ndarray:
    return np.array([_scalar.value(x) for x in vector], dtype=float)


def _constants(T, values) -> np.ndarray:
    return np.array([T(float(x)) for x in values], dtype=object)


class _Result:
    """A signed distance as the float ring reads it."""

    __slots__ = ("distance", "grad_W", "id_G")

    def __init__(self, result):
        self.distance = _scalar.value(result.distance)
        self.grad_W = _values(result.grad_W)
        self.id_G = result.id_G


class _FloatQuery:
    """A converted ``QueryObject`` seen through the one query a
    :class:`SceneGraphSonarRing` makes, with float answers."""

    def __init__(self, T, query_object):
        self._T, self._query = T, query_object

    def ComputeSignedDistanceToPoint(self, point, threshold):
        return [_Result(r) for r in self._query.ComputeSignedDistanceToPoint(
            _constants(self._T, point), float(threshold))]


@functools.cache
def _host_class(T):
    class TwinSystem(LeafSystem_[T], Tunable):
        """A twin: a system of scalar type T that runs a float system."""

    return TwinSystem


def _host(T, system):
    """A new twin of ``system`` (a :class:`Tunable` float system), empty
    but for ``system``'s tunables, declared as its own one abstract
    parameter with the same default.

    **Choice (the twin carries the tunables).** Drake converts a context
    (``SetTimeStateAndParametersFrom``) by copying each abstract parameter
    as it is, so the twin's parameter takes the value set in the float
    context (a robot's :meth:`set_params`), and a default converted context
    runs the float system's defaults. The twin runs ``system`` for the
    default and ``system`` built from any other value (the float system's
    own rebuild, checked as :meth:`Tunable.set_tunables` checks it)."""
    twin = _host_class(T)()
    twin._float_system = system
    twin._declare_tunables(system._tunables_default,
                           system._tunables_rebuild, itself=system)
    # A float context of ``system`` holding the twin context's tunables,
    # its own twin already computed (a clone carries it): one rebuild per
    # change of the parameter, not one per update.
    twin._floats_cache = twin.DeclareCacheEntry(
        "float_context", ValueProducer(
            allocate=AbstractValue.Make(Shared(None)).Clone,
            calc=functools.partial(_calc_floats, twin)),
        prerequisites_of_calc={twin.tunables_ticket()})
    return twin


def _calc_floats(twin, context, cached):
    system = twin._float_system
    floats = system.CreateDefaultContext()
    floats.get_mutable_abstract_parameter(
        system._tunables_index).set_value(Shared(twin.get_tunables(context)))
    system._twin(floats)
    cached.set_value(Shared(floats))


def _float_context(twin, context):
    """A float context of the twin's system with ``context``'s tunables,
    its own to change."""
    return twin._floats_cache.Eval(context).value.Clone()


def _input(system, k):
    # By index, as System has it (the noise models name theirs without).
    return System_[float].get_input_port(system, k)


def _output(system, k):
    return System_[float].get_output_port(system, k)


def ring_twin(T, ring):
    """The twin of a sonar ring (``SampledRing``): pose (and query object)
    in, the ranges of the float ring's ``measure`` on the values out."""
    from pydrake.geometry import QueryObject_
    twin = _host(T, ring)
    pose = twin.DeclareVectorInputPort("pose", 3)
    query = None
    if hasattr(ring, "get_query_object_input_port"):
        query = twin.DeclareAbstractInputPort(
            "query_object", AbstractValue.Make(QueryObject_[T]()))
    n = ring.get_ranges_output_port().size()
    state = twin.DeclareDiscreteState(_constants(T, np.full(
        n, ring.sonar.max_range)))
    twin.DeclareStateOutputPort("ranges", state)

    def sample(context, discrete_state):
        where = _values(pose.Eval(context))
        tuned = twin._twin(context)  # the ring, or one of other tunables
        if query is None:
            ranges = tuned.measure(where)
        else:
            ranges = tuned.measure(_FloatQuery(T, query.Eval(context)), where)
        discrete_state.set_value(state, _constants(T, ranges))

    twin.DeclarePeriodicDiscreteUpdateEvent(
        period_sec=ring.sonar.period, offset_sec=0.0, update=sample)
    twin.DeclareInitializationDiscreteUpdateEvent(update=sample)
    twin.set_name(ring.get_name())
    return twin


def planner_twin(T, planner):
    """The twin of a planner (``SonarPlanner``): each period the float
    planner's own update runs on a float context holding the values of
    the twin's inputs and state (and its tunables), and the twin keeps
    what it wrote."""
    twin = _host(T, planner)
    sizes = [planner.get_input_port(k).size()
             for k in range(planner.num_input_ports())]
    inputs = [twin.DeclareVectorInputPort(planner.get_input_port(k)
                                          .get_name(), n)
              for k, n in enumerate(sizes)]
    prototype = planner.CreateDefaultContext()
    groups = [twin.DeclareDiscreteState(_constants(
        T, prototype.get_discrete_state(k).CopyToVector()))
        for k in range(prototype.num_discrete_state_groups())]
    memory = twin.DeclareAbstractState(prototype.get_abstract_state(0))
    for k in range(planner.num_output_ports()):
        # The planner's outputs are its state (reference, mode), in order.
        twin.DeclareStateOutputPort(planner.get_output_port(k).get_name(),
                                    groups[k])

    def update(context, state):
        floats = _float_context(twin, context)
        floats.SetTime(_scalar.value(context.get_time()))
        for port, source in zip(inputs, range(len(inputs))):
            planner.get_input_port(source).FixValue(
                floats, _values(port.Eval(context)))
        for k, group in enumerate(groups):
            floats.SetDiscreteState(k, _values(
                context.get_discrete_state(group).CopyToVector()))
        floats.SetAbstractState(0, context.get_abstract_state(
            memory).get_value())
        status = planner._update(floats, floats.get_mutable_state())
        if status.severity() == EventStatus.Severity.kReachedTermination:
            return EventStatus.ReachedTermination(twin, status.message())
        discrete = state.get_mutable_discrete_state()
        for k, group in enumerate(groups):
            discrete.set_value(group, _constants(
                T, floats.get_discrete_state(k).CopyToVector()))
        state.get_mutable_abstract_state(memory).set_value(
            floats.get_abstract_state(0).get_value())
        return EventStatus.Succeeded()

    twin.DeclarePeriodicUnrestrictedUpdateEvent(
        period_sec=planner.params.dt, offset_sec=0.0, update=update)
    twin.DeclareForcedUnrestrictedUpdateEvent(update)
    twin.set_name(planner.get_name())
    return twin


def vector_twin(T, system):
    """The twin of a system of vector ports and discrete state groups
    (the noise models): its outputs and updates are ``system``'s on a
    float context holding the values of the twin's time, inputs and
    state (and its tunables). Its periodic updates run at ``system._period`` when it has
    discrete state, and its initialization update as ``system``'s.

    AutoDiffXd only: Drake's ``Build`` inspects a system that converts to
    Expression for direct feedthrough by evaluating its outputs on
    symbolic inputs, which a float system cannot take; without the
    Expression conversion Drake assumes the feedthrough, as it did of the
    float system."""
    twin = _host(T, system)
    inputs = [twin.DeclareVectorInputPort(
        _input(system, k).get_name(), _input(system, k).size())
        for k in range(system.num_input_ports())]
    prototype = system.CreateDefaultContext()
    groups = [twin.DeclareDiscreteState(_constants(
        T, prototype.get_discrete_state(k).CopyToVector()))
        for k in range(prototype.num_discrete_state_groups())]

    def floats(context):
        values = _float_context(twin, context)
        values.SetTime(_scalar.value(context.get_time()))
        for k, port in enumerate(inputs):
            _input(system, k).FixValue(values,
                                              _values(port.Eval(context)))
        for k, group in enumerate(groups):
            values.SetDiscreteState(k, _values(
                context.get_discrete_state(group).CopyToVector()))
        return values

    for k in range(system.num_output_ports()):
        port = _output(system, k)
        twin.DeclareVectorOutputPort(
            port.get_name(), port.size(),
            lambda context, output, port=port: output.SetFromVector(
                _constants(T, port.Eval(floats(context)))))

    def copy_back(values, discrete_state):
        # ``values``: the float system's DiscreteValues.
        for k, group in enumerate(groups):
            discrete_state.set_value(group, _constants(
                T, values.get_vector(k).CopyToVector()))

    if groups:
        def step(context, discrete_state):
            copy_back(system.EvalUniquePeriodicDiscreteUpdate(
                floats(context)), discrete_state)

        def start(context, discrete_state):
            values = floats(context)
            system.ExecuteInitializationEvents(values)
            copy_back(values.get_discrete_state(), discrete_state)

        twin.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=system._period, offset_sec=0.0, update=step)
        twin.DeclareInitializationDiscreteUpdateEvent(update=start)
    twin.set_name(system.get_name())
    return twin
