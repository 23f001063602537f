"""The errors a scenario can raise, kept apart so that the schema
(:mod:`~drake_adaptive.worlds.scenario`) and the checks
(:mod:`~drake_adaptive.worlds.validation`) both use them without importing
each other."""

import dataclasses
import typing


class ScenarioError(ValueError):
    """A scenario that cannot be used; the message names the file (or
    ``<python>`` for one built in code) and the field.
    :func:`~drake_adaptive.worlds.scenario.load_scenario` and
    :func:`~drake_adaptive.worlds.validation.validate_scenario` raise its
    subclass :class:`ScenarioValidationError`."""


@dataclasses.dataclass(frozen=True)
class Problem:
    """One thing wrong with a scenario."""

    source: str
    """The file (or a label such as ``<python>`` for a scenario built in
    code)."""
    field: str
    """Where: e.g. ``obstacles[2].radius``; empty for the file itself."""
    message: str

    def __str__(self):
        where = f"{self.field}: " if self.field else ""
        return f"{self.source}: {where}{self.message}"


class ScenarioValidationError(ScenarioError):
    """Raised with every problem found: ``problems`` lists them, and
    ``str()`` is one line per problem. A ``ScenarioError``."""

    def __init__(self, problems: typing.Sequence[Problem]):
        self.problems = list(problems)
        super().__init__("\n".join(str(p) for p in self.problems))
