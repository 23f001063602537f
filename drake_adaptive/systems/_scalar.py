"""Math on Drake's scalar types, for the non-float paths of the systems.

The float instantiations of the plant and controller use the ``math``
module directly (they run every tick); AutoDiffXd and Expression go through
:func:`ops`, which names one set of functions per scalar type. The
non-smooth ones (min, max, the choice in :func:`_Ops.where`) follow Drake:
AutoDiffXd takes the derivative of the active branch; Expression keeps the
choice symbolic (``min``/``max``/``if_then_else``), which prints and
evaluates but cannot be differentiated symbolically.
"""

import functools

import pydrake.math as dmath
import pydrake.symbolic as sym
from pydrake.autodiffutils import AutoDiffXd

SINC_SERIES = 1e-4
"""Below this |x|, sinc(x) is its series 1 - x²/6 (exact to rounding and
with the exact derivative -x/3), so that straight-line motion has no 0/0."""


def dtype(T):
    """The NumPy dtype that holds values of scalar type ``T``."""
    return float if T in (None, float) else object


def value(x) -> float:
    """The float value of a float, AutoDiffXd or constant Expression."""
    if isinstance(x, AutoDiffXd):
        return x.value()
    if isinstance(x, sym.Expression):
        return x.Evaluate()
    return float(x)


def is_number(x) -> bool:
    """Whether ``x`` has a float value (not an Expression with
    variables)."""
    return not isinstance(x, sym.Expression) or x.GetVariables().empty()


class _Ops:
    """cos, sin, atan2, sqrt, abs, min, max, sinc and a branch choice."""

    def __init__(self, T):
        self.T = T
        self.cos, self.sin = dmath.cos, dmath.sin
        self.atan2, self.sqrt, self.abs = dmath.atan2, dmath.sqrt, dmath.abs
        self.min, self.max = dmath.min, dmath.max
        self.symbolic = T == sym.Expression

    def where(self, condition, if_true, if_false):
        """``if_true`` where ``condition`` holds. For AutoDiffXd the
        condition is decided on values (the derivative is the chosen
        branch's); for Expression it becomes ``if_then_else``."""
        if self.symbolic:
            return sym.if_then_else(condition, _expression(if_true),
                                    _expression(if_false))
        return if_true if condition else if_false

    def sinc(self, x):
        """sin(x)/x, 1 at 0."""
        series = 1.0 - x * x / 6.0
        if self.symbolic:
            return sym.if_then_else(
                dmath.abs(x) < SINC_SERIES, series, dmath.sin(x) / x)
        return series if abs(value(x)) < SINC_SERIES else dmath.sin(x) / x


@functools.lru_cache(maxsize=None)
def ops(T) -> _Ops:
    """The math functions for scalar type ``T`` (AutoDiffXd or
    Expression)."""
    return _Ops(T)


def _expression(x):
    return x if isinstance(x, sym.Expression) else sym.Expression(float(x))
