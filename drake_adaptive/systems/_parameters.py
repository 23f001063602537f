"""A system's tunables as one Drake abstract parameter of its Context.

**Choice (abstract parameters).** Each library system keeps its tunables
(the parameter dataclasses it was built with, and the few numbers beside
them) as ONE abstract parameter, a value that is replaced as a whole,
never numeric parameter groups: the dataclasses are checked as a whole
(limits between fields, e.g. d_s against d_e, v_c against v_max), which a
vector of numbers changed one entry at a time would skip; and every value
keeps the type and the messages of the constructors. The constructor's
values are the defaults (a default context runs as the system was
built). What fixes the system's shape is not a parameter: port sizes (the
sonar count) and periods (Drake's periodic events are declared at
construction).

**Choice (what is derived).** A system computes its constants (ray
directions, gains in use, limits per period) in its constructor. For a
context whose parameter differs from the constructor's, the context's
cache holds a *twin*: the same system class built from that parameter,
never added to a diagram, whose pure methods (no port, no context) the
system calls. So a tuned context runs exactly what a system built with
those values runs, and nothing on the system changes: the twin lives in
the context's cache (recomputed only when the parameter changes) and a
context cloned for another thread shares it read-only.
"""

from pydrake.common.value import AbstractValue, Value
from pydrake.systems.framework import AbstractParameterIndex, ValueProducer


class Shared:
    """A cache, parameter or state value copied as itself: what it holds
    is never changed (frozen parameters, a twin system with no state, a
    planner's immutable memory)."""

    __slots__ = ("value",)

    def __init__(self, value):
        self.value = value

    def __deepcopy__(self, memo):
        return self

    def __copy__(self):
        return self


class Tunable:
    """Mixin of a LeafSystem whose tunables are one abstract parameter.

    Call :meth:`_declare_tunables` in the constructor with the
    constructor's (checked, copied) value and a ``rebuild`` that makes the
    twin for another value (raising the constructor's ``ValueError`` for a
    bad one). Read :meth:`_twin` in calcs and updates."""

    def _declare_tunables(self, value, rebuild, *, itself=None) -> None:
        # ``itself``: what a context of the default value runs (this
        # system; the float system, for its converted twin of
        # systems/_twins.py).
        self._tunables_default = value
        self._tunables_rebuild = rebuild
        # None for self: no reference cycle through the system.
        self._tunables_itself = itself
        self._tunables_index = AbstractParameterIndex(
            self.DeclareAbstractParameter(Value[object](Shared(value))))
        self._twin_cache = self.DeclareCacheEntry(
            "tunables", ValueProducer(
                allocate=AbstractValue.Make(Shared(None)).Clone,
                calc=self._calc_twin),
            prerequisites_of_calc={
                self.abstract_parameter_ticket(self._tunables_index)})

    def tunables_ticket(self):
        """The ticket of the tunables (for a calc's prerequisites)."""
        return self.abstract_parameter_ticket(self._tunables_index)

    def get_tunables(self, context):
        """The tunables in this system's ``context`` (do not change it:
        set another with :meth:`set_tunables`)."""
        return context.get_abstract_parameter(
            self._tunables_index).get_value().value

    def check_tunables(self, value) -> None:
        """Raises what the constructor raises for ``value`` (a
        ``ValueError`` naming the field), or for a change of what is the
        system's shape."""
        if value != self._tunables_default:
            self._tunables_rebuild(value)

    def set_tunables(self, context, value) -> None:
        """Sets the tunables in this system's ``context``, checked as the
        constructor checks them (:meth:`check_tunables`)."""
        self.check_tunables(value)
        context.get_mutable_abstract_parameter(
            self._tunables_index).set_value(Shared(value))

    def _calc_twin(self, context, cached):
        value = self.get_tunables(context)
        if value != self._tunables_default:
            twin = self._tunables_rebuild(value)
        else:
            twin = (self if self._tunables_itself is None
                    else self._tunables_itself)
        cached.set_value(Shared(twin))

    def _twin(self, context):
        """This system built from ``context``'s tunables (itself when they
        are the constructor's; for a converted twin, the float system it
        runs, or one built from them)."""
        return self._twin_cache.Eval(context).value
