"""Every C++-style port accessor (``get_pose_input_port()``) of the
package's systems returns the port it is named for, and every port of
those systems has one (systems/_ports.py)."""

import importlib
import inspect
import pkgutil

import pytest
from pydrake.geometry import SceneGraph
from pydrake.systems.framework import InputPort, OutputPort

import drake_adaptive as da
import drake_adaptive.planners
import drake_adaptive.systems
from drake_adaptive.systems.robot_geometry import RobotBodyGeometry
from drake_adaptive.planners import make_planner, planner_names
from drake_adaptive.systems._ports import port_accessor

FIG7 = "scenarios/fig7_four_squares.yaml"


def our_systems():
    """One of each of the package's systems that has an accessor: the
    leaves of the kinematic and the multibody loop, the SceneGraph ring
    and body, and every planner kind."""
    scenario = da.load_scenario(FIG7)
    systems = {}
    for robot in ("kinematic", "multibody"):
        diagram = da.build_diagram(scenario, 0, robot=robot)
        # The robot's systems sit in its sub-Diagram.
        for system in diagram.GetSystems() + diagram.GetSubsystemByName(
                "robot").GetSystems():
            systems.setdefault(type(system).__name__, system)
    systems["SceneGraphSonarRing"] = da.SceneGraphSonarRing()
    systems["RobotBodyGeometry"] = RobotBodyGeometry(SceneGraph(), name="me")
    systems["GoalInput"] = da.loop.robots.GoalInput(robot="me")
    for kind in planner_names():
        systems[f"planner {kind}"] = make_planner(kind)
    return {name: system for name, system in systems.items()
            if type(system).__module__.startswith("drake_adaptive")}


SYSTEMS = our_systems()


def accessors(system) -> dict:
    return {name: getattr(type(system), name) for name in dir(type(system))
            if isinstance(getattr(type(system), name, None), port_accessor)}


def classes_with_accessors() -> set:
    """Every class of systems/ and planners/ that declares an accessor."""
    found = set()
    for package in (drake_adaptive.systems, drake_adaptive.planners):
        for info in pkgutil.iter_modules(package.__path__):
            module = importlib.import_module(f"{package.__name__}.{info.name}")
            for _, cls in inspect.getmembers(module, inspect.isclass):
                if any(isinstance(value, port_accessor)
                       for value in vars(cls).values()):
                    found.add(cls)
    return found


def definition(cls):
    """Where ``cls``'s body is written (its first method), or None: a
    template system's instantiations (float, AutoDiff, Expression) share
    one, and ``inspect.getsource`` finds none of them."""
    places = [(value.__code__.co_filename, value.__code__.co_firstlineno)
              for value in vars(cls).values()
              if inspect.isfunction(value)
              and value.__module__.startswith("drake_adaptive")]
    return min(places, default=None)


def test_every_class_with_an_accessor_is_checked():
    checked = {definition(cls) for system in SYSTEMS.values()
               for cls in type(system).__mro__}
    declared = {definition(cls): cls.__qualname__
                for cls in classes_with_accessors()}
    assert len(declared) >= 8
    missing = [name for where, name in declared.items()
               if where not in checked]
    assert not missing, missing


@pytest.mark.parametrize("name", sorted(SYSTEMS))
def test_each_accessor_returns_the_port_it_is_named_for(name):
    system = SYSTEMS[name]
    found = accessors(system)
    assert found, f"{name} has no port accessor"
    for accessor_name in found:
        port = getattr(system, accessor_name)()
        kind = "input" if isinstance(port, InputPort) else "output"
        assert isinstance(port, (InputPort, OutputPort))
        assert port.get_system() is system
        assert accessor_name == f"get_{port.get_name()}_{kind}_port"
        assert getattr(type(system), accessor_name)(system) is port
        assert found[accessor_name].__doc__ == (
            f"The ``{port.get_name()}`` {kind} port.")


@pytest.mark.parametrize("name", sorted(SYSTEMS))
def test_every_port_has_an_accessor(name):
    system = SYSTEMS[name]
    found = set(accessors(system))
    for i in range(system.num_input_ports()):
        port = system.get_input_port(i)
        assert f"get_{port.get_name()}_input_port" in found
    for i in range(system.num_output_ports()):
        port = system.get_output_port(i)
        assert f"get_{port.get_name()}_output_port" in found


@pytest.mark.parametrize("name", sorted(SYSTEMS))
def test_parameter_properties_hand_out_equal_copies_and_refuse_writes(name):
    system = SYSTEMS[name]
    for attribute, value in inspect.getmembers(type(system)):
        if not (isinstance(value, property) and value.__doc__
                and value.__doc__.startswith("A copy of")):
            continue
        first, second = getattr(system, attribute), getattr(system, attribute)
        assert first == second and first is not second, attribute
        with pytest.raises(AttributeError):
            setattr(system, attribute, first)
