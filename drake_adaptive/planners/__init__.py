"""Planners by name: every one a
:class:`~drake_adaptive.planners._base.SonarPlanner`, with its ports and
contract (inputs ``pose`` (3), ``ranges`` (one per sensor of the ring,
8 for the paper's), ``goal`` (2); outputs
``reference`` (2), ``mode`` (1, a :class:`~drake_adaptive.mode.Mode`
value); a periodic unrestricted update every ``params.dt``), so that any
one drops into the same diagrams. ``make_planner(kind, params=...,
sonar=...)`` builds one; ``planner_names()`` lists them, the one list of
planners (the benchmarks and the batch engine take theirs from it);
``"paper"`` is the default everywhere.

Modules are imported when a planner is made, so that importing this
registry (as ``worlds/scenario.py`` validation does) stays cheap.
"""

import importlib
import inspect

from drake_adaptive.params import (
    PlannerParams, RobotParams, SonarParams, check_instance)

DEFAULT_PLANNER = "paper"

_REGISTRY = {
    "paper": ("drake_adaptive.planners.paper", "AdaptivePathPlanner",
              "Wai & Liu's adaptive planner as the paper gives it "
              "(section III), unchanged."),
    "extended": ("drake_adaptive.planners.extended", "ExtendedPlanner",
                 "the paper's rules plus a gap-adaptive safety distance, "
                 "steered by a path on a map of the echoes seen (forgetting "
                 "what is not seen again for 60 s); without a path, a "
                 "TangentBug leave rule, one turn back and hit-point "
                 "memory."),
    "bug2": ("drake_adaptive.planners.bug2", "Bug2Planner",
             "Lumelsky & Stepanov's Bug2: m-line, hit and leave points."),
    "tangent-bug": ("drake_adaptive.planners.tangent_bug",
                    "TangentBugPlanner",
                    "Kamon, Rivlin & Rimon's TangentBug on the sonar "
                    "ring's local tangent graph."),
    "vfh": ("drake_adaptive.planners.vfh", "VFHPlanner",
            "Borenstein & Koren's vector field histogram on a sonar "
            "certainty grid."),
}


def planner_names() -> list[str]:
    """The registered planner kinds, the default first."""
    return list(_REGISTRY)


def planner_description(kind: str) -> str:
    """The one-line description of planner ``kind``."""
    return _REGISTRY[_checked(kind)][2]


def _checked(kind: str) -> str:
    if not isinstance(kind, str):
        raise TypeError(f"kind must be a planner name, one of "
                        f"{', '.join(_REGISTRY)}; got "
                        f"{type(kind).__name__} {kind!r}")
    if kind not in _REGISTRY:
        raise ValueError(f"kind: unknown planner {kind!r}; known: "
                         f"{', '.join(_REGISTRY)}")
    return kind


def planner_class(kind: str):
    """The LeafSystem class of planner ``kind``."""
    module, name, _ = _REGISTRY[_checked(kind)]
    return getattr(importlib.import_module(module), name)


def ring_problems(kind: str, sonar: SonarParams) -> list:
    """Why planner ``kind`` cannot read ``sonar``'s ring ((field,
    message) pairs; none for a planner that reads any ring). Imports the
    planner's module only for a ring other than the paper's eight."""
    if list(sonar.angles_deg) == SonarParams().angles_deg:
        return []
    return planner_class(kind).ring_problems(sonar)


def make_planner(kind: str = DEFAULT_PLANNER, *,
                 params: PlannerParams = None, sonar: SonarParams = None,
                 robot: RobotParams = None):
    """A new planner system of ``kind`` (see :func:`planner_names`).
    ``robot`` goes to the planners whose constructor takes it (``extended``
    paces itself by the robot's v_max, a_max and body); the others do not
    read it."""
    cls = planner_class(kind)
    check_instance("make_planner", "robot", robot, RobotParams,
                   "a RobotParams")
    if robot is not None and "robot" in inspect.signature(cls).parameters:
        return cls(params=params, sonar=sonar, robot=robot)
    return cls(params=params, sonar=sonar)
