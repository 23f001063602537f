"""Valid calls of the public entry points, for the tests that break one
argument of them at a time (tests/test_api_arguments.py case by case,
tests/test_api_probe.py every argument with every kind of wrong value)."""

from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

import drake_adaptive as da

START, GOAL = [0.0, 0.0, 0.0], [2.0, 0.0]


def bare_plant():
    """A MultibodyPlant not yet finalized, with its SceneGraph."""
    return AddMultibodyPlantSceneGraph(DiagramBuilder(), time_step=0.001)


def shipped_robot_plant():
    """(builder, plant, scene_graph): the shipped robot on a floor, the
    plant finalized."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder,
                                                     time_step=0.001)
    da.add_floor(plant)
    da.add_robot_model(plant)
    plant.Finalize()
    return builder, plant, scene_graph


def robot(**kwargs):
    """A kinematic robot "r" from START to GOAL, ``kwargs`` changed."""
    arguments = dict(name="r", start=START, goal=GOAL)
    arguments.update(kwargs)
    return da.add_adaptive_robot(DiagramBuilder(), **arguments)


def multibody_robot(**kwargs):
    """The shipped MultibodyPlant robot "r", ``kwargs`` changed."""
    builder, plant, scene_graph = shipped_robot_plant()
    arguments = dict(name="r", start=START, goal=GOAL, plant=plant,
                     scene_graph=scene_graph)
    arguments.update(kwargs)
    return da.add_adaptive_robot(builder, **arguments)


def a_logged_diagram():
    """(diagram, robot): a kinematic robot with its logs, built."""
    builder = DiagramBuilder()
    r = da.add_adaptive_robot(builder, name="r", start=START, goal=GOAL,
                              log=True)
    return builder.Build(), r
