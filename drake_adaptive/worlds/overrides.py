"""Scenario overrides: dotted fields set on a copy of a scenario (one
parser for ``--set``, sweep grids and batch tasks).

- :func:`apply_overrides` takes ``(name, value)`` pairs (a sweep's grid, a
  task's overrides: typed values from YAML or Python) or ``FIELD=VALUE``
  strings (``--set``: the value read as ``true``/``false``, an integer, a
  number, else text) and returns a copy; the scenario given is not
  changed.
- Every problem is one line: an :class:`UnknownField` (also a
  ``KeyError``) for a field that does not exist, a :class:`WrongType`
  (also a ``TypeError``) for a value of the wrong kind, an
  :class:`OverrideError` for a ``--set`` that is not ``FIELD=VALUE``; all
  are ``ValueError``. Value ranges are left to ``validate_scenario``.
- A group may name settings that set several of its fields at once (its
  ``SETTINGS``: ``sonar.ring=laser270`` sets the sonar's angles, beam
  width and rays, ``SonarParams.with_ring``).
- A value takes its field's type: an integer where a number is meant is
  a float (YAML reads ``1`` as an int), an integral float where an
  integer is meant an int; a boolean is never a number.
"""

import dataclasses
import math
import typing


class OverrideError(ValueError):
    """An override that cannot be applied; ``str()`` is one line."""

    def __str__(self):
        return str(self.args[0]) if self.args else ""


class UnknownField(OverrideError, KeyError):
    """The dotted name is not a scenario field."""


class WrongType(OverrideError, TypeError):
    """The value is not of its field's type."""


def parse_setting(text: str) -> tuple:
    """``FIELD=VALUE`` (one ``--set``) as ``(field, value)``."""
    if not isinstance(text, str):
        raise OverrideError(f"--set {text!r}: expected FIELD=VALUE text")
    name, sep, value = text.partition("=")
    name = name.strip()
    if not sep or not name:
        raise OverrideError(f"--set {text!r}: expected FIELD=VALUE, e.g. "
                            "planner.d_s=0.12")
    return name, _parse_value(value)


def _parse_value(text: str):
    lowered = text.strip().lower()
    if lowered in ("true", "false"):
        return lowered == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except (ValueError, OverflowError):
            pass
    return text


def _pairs(overrides) -> list:
    """``overrides`` as (name, value, how-to-name-it) triples."""
    out = []
    for item in overrides:
        if isinstance(item, str):
            name, value = parse_setting(item)
            out.append((name, value, f"--set {item!r}: {name}"))
        elif isinstance(item, (tuple, list)) and len(item) == 2 and \
                isinstance(item[0], str):
            out.append((item[0], item[1], item[0]))
        else:
            raise OverrideError(f"override {item!r}: expected FIELD=VALUE "
                                "or a (field, value) pair")
    return out


def apply_overrides(scenario, overrides: typing.Iterable) -> typing.Any:
    """A copy of ``scenario`` with each override applied (see the
    module)."""
    for name, value, shown in _pairs(overrides):
        scenario = _replace(scenario, name.split("."), value, shown)
    return scenario


def _field_types(cls) -> dict:
    return {f.name: f for f in dataclasses.fields(cls)}


def _replace(obj, parts, value, full):
    fields = _field_types(type(obj))
    head = parts[0]
    setting = getattr(type(obj), "SETTINGS", {}).get(head)
    if setting is not None and len(parts) == 1:
        # A name that sets several fields at once (``sonar.ring``).
        if not isinstance(value, str):
            raise WrongType(f"{full}: expected a name, got {value!r}")
        try:
            return getattr(obj, setting)(value)
        except ValueError as e:
            raise OverrideError(f"{full}: {e}") from None
    if head not in fields or head.startswith("_"):
        raise UnknownField(f"{full}: no such scenario field")
    current = getattr(obj, head)
    if len(parts) > 1:
        if not dataclasses.is_dataclass(current):
            raise UnknownField(f"{full}: {head} has no fields")
        new = _replace(current, parts[1:], value, full)
    else:
        if dataclasses.is_dataclass(current):
            raise WrongType(f"{full}: is a group of fields; name one of "
                            f"{', '.join(_field_types(type(current)))}")
        new = _coerce(current, value, full)
    return dataclasses.replace(obj, **{head: new})


def _coerce(current, value, full):
    kind = type(current)

    def wrong():
        shown = repr(value)
        shown = shown if len(shown) <= 60 else shown[:57] + "..."
        return WrongType(f"{full}: expected a {kind.__name__}, got {shown}")
    if isinstance(value, bool) and kind is not bool:
        raise wrong()
    if kind is float and isinstance(value, (int, float)):
        try:
            return float(value)
        except OverflowError:
            raise wrong() from None
    if kind is int and isinstance(value, int):
        return value
    if kind is int and isinstance(value, float) and math.isfinite(value) \
            and value.is_integer():
        return int(value)
    if kind in (list, str, bool) and isinstance(value, kind):
        return value
    raise wrong()


_PLACES = ("starts", "goal", "obstacles", "workspace")
"""Fields of where things are, which differ from world to world of a
batch: the world's own to answer for, not the batch's settings."""


def settings_problems(scenario, overrides: typing.Iterable) -> list:
    """Every value of ``overrides`` on ``scenario`` (a batch's typical
    world) that the scenario's validation refuses outside the world's own
    places (starts, goal, obstacles), one line each; a field name or type
    that is wrong raises as :func:`apply_overrides` does. A batch calls it
    once, before anything runs, so that ``--set planner.d_s=-1`` is one
    line and exit 2, not an ``error`` row per world."""
    from drake_adaptive.worlds.validation import check_scenario
    changed = apply_overrides(scenario, overrides)
    return [f"{p.field}: {p.message}" for p in check_scenario(changed)
            if not p.field.startswith(_PLACES)]
