"""The C++-style port accessors of this package's systems.

Drake's C++ systems offer ``get_pose_input_port()``-style accessors and
users of a Drake library reach for them; the Python systems keep each
port in a private field (``self._pose_input``, as pydrake's
``visualization/_video.py`` does). One accessor type serves every system:
an accessor is one line naming its field, and its docstring is made from
its own name, so that ``help()`` shows which port it returns.
tests/test_ports.py checks that every accessor returns the port it is
named for.
"""


class port_accessor:
    """A method returning the port kept in ``self.<field>``::

        get_pose_input_port = port_accessor("_pose_input")

    ``system.get_pose_input_port()`` returns ``system._pose_input``.
    """

    def __init__(self, field: str):
        self._field = field

    def __set_name__(self, owner, name: str) -> None:
        # get_<port name>_<input|output>_port
        port, _, kind = name.removeprefix("get_").removesuffix(
            "_port").rpartition("_")
        self.__name__ = name
        self.__doc__ = f"The ``{port}`` {kind} port."

    def __get__(self, system, owner=None):
        if system is None:
            return self
        field = self._field
        return lambda: getattr(system, field)

    def __call__(self, system):
        """``Class.get_x_port(system)``, as for a plain method."""
        return getattr(system, self._field)
