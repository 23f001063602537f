"""A SceneGraph QueryObject of a world, for the tests that measure with
SceneGraphSonarRing outside a simulation (test_scenegraph_sonar,
test_scenegraph_broadphase)."""

from pydrake.systems.framework import DiagramBuilder

from drake_adaptive import Scenario, add_scenario_world

_ALIVE = []
"""A QueryObject refers to its context; keep diagrams and contexts."""


def world_query(obstacles=None, scenario=None):
    """The query object of ``scenario``'s world (default: a scenario of
    ``obstacles``)."""
    builder = DiagramBuilder()
    if scenario is None:
        scenario = Scenario(obstacles=list(obstacles or []))
    _, scene_graph = add_scenario_world(builder, scenario)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    _ALIVE.append((diagram, context))
    return scene_graph.get_query_output_port().Eval(
        scene_graph.GetMyContextFromRoot(context))
