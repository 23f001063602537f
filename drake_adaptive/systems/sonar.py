"""A ring of range sensors (by default the paper's eight sonars), cast
against known planar obstacles."""

import math
import typing

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_adaptive.params import (
    SonarParams, checked_params, copied_property, frozen_copy)
from drake_adaptive.systems._kernels import (
    beam_minimum, cast_body_rays, warm_up)
from drake_adaptive.systems.beams import body_beam_angles
from drake_adaptive.geometry.obstacles import (
    Obstacle, ObstacleField, check_obstacles)
from drake_adaptive.systems import _twins
from drake_adaptive.systems._parameters import Tunable
from drake_adaptive.systems._ports import port_accessor


class SonarGeometry:
    """Where each ray of the ring starts and points, given the robot pose.

    Shared by every sonar model so that they all agree on the beams; the
    beam directions are :mod:`beams`'. Holds only arrays computed once."""

    def __init__(self, sonar: SonarParams):
        sonar = frozen_copy(sonar)
        self._mount_radius = float(sonar.mount_radius)
        angles = body_beam_angles(sonar)
        self.beam_angles = angles
        if sonar.beam_width_deg > 0.0 and sonar.rays_per_beam > 1:
            half = math.radians(sonar.beam_width_deg) / 2.0
            spread = np.linspace(-half, half, sonar.rays_per_beam)
        else:
            spread = np.zeros(1)
        self.rays_per_beam = len(spread)
        self.ray_count = len(angles) * len(spread)
        self.ray_offsets = (angles[:, None] + spread[None, :]).ravel()
        # Rays leave the body edge along the beam's centre line.
        self._mount = np.repeat(angles, len(spread))
        # The same rays in the body frame.
        self.origin_x = sonar.mount_radius * np.cos(self._mount)
        self.origin_y = sonar.mount_radius * np.sin(self._mount)
        self.dir_x = np.cos(self.ray_offsets)
        self.dir_y = np.sin(self.ray_offsets)

    def rays(self, pose) -> tuple[np.ndarray, np.ndarray]:
        """(origins, unit directions), each (sensors · rays_per_beam, 2)."""
        u, v, theta = pose[0], pose[1], pose[2]
        mount = theta + self._mount
        radius = self._mount_radius
        origins = np.empty((len(mount), 2))
        origins[:, 0] = u + radius * np.cos(mount)
        origins[:, 1] = v + radius * np.sin(mount)
        heading = theta + self.ray_offsets
        directions = np.empty((len(heading), 2))
        directions[:, 0] = np.cos(heading)
        directions[:, 1] = np.sin(heading)
        return origins, directions

    def beam_ranges(self, ray_ranges: np.ndarray) -> np.ndarray:
        """Nearest echo per sonar from the ranges of its rays."""
        return ray_ranges.reshape(-1, self.rays_per_beam).min(axis=1)


class SampledRing(LeafSystem, Tunable):
    """What every sonar ring model shares: a ``pose`` input, a ``ranges``
    output holding the last sample (state, so nothing feeds through to it),
    and a sample every ``sonar.period`` and at initialization. A model adds
    its own inputs and implements :meth:`_read`.

    The parameters are copied at construction (``sonar`` hands out a
    copy), and nothing on the system changes after it: every sample is a
    function of the context alone, so one diagram may be simulated from
    several threads at once. The parameters are also the default of the
    ring's one abstract parameter (a SonarParams, see
    :mod:`drake_adaptive.systems._parameters`); a context may hold others
    but for the period and the sonar count, the system's shape."""

    get_pose_input_port = port_accessor("_pose_input")
    get_ranges_output_port = port_accessor("_ranges_output")

    def __init__(self, sonar: SonarParams):
        # Converts to the float-valued twin of systems/_twins.py.
        super().__init__(_twins.twin_converter(_twins.ring_twin))
        sonar = checked_params(type(self).__name__, "sonar", sonar,
                               SonarParams)
        sonar.validate()
        self._sonar = sonar
        self._declare_tunables(sonar, self._checked_rebuild)
        self._max_range = float(sonar.max_range)
        # Beyond this distance from P nothing can echo.
        self._reach = float(sonar.mount_radius) + self._max_range
        self._geometry = SonarGeometry(sonar)
        self._no_echo = np.full(len(sonar.angles_deg), self._max_range)
        self._no_echo.flags.writeable = False
        self._pose_input = self.DeclareVectorInputPort("pose", 3)
        self._ranges_state = self.DeclareDiscreteState(self._no_echo.copy())
        self._ranges_output = self.DeclareStateOutputPort(
            "ranges", self._ranges_state)
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=sonar.period, offset_sec=0.0, update=self._sample)
        self.DeclareInitializationDiscreteUpdateEvent(update=self._sample)

    sonar = copied_property(
        "_sonar",
        "A copy of the parameters the ring was built with (SonarParams).")

    def _read(self, context, ring) -> np.ndarray:
        """The ranges at the instant of ``context``, measured by ``ring``
        (this system, or its twin for the context's parameters)."""
        raise NotImplementedError

    def _rebuilt(self, sonar: SonarParams):
        """This ring's class built from ``sonar`` (its twin)."""
        raise NotImplementedError

    def _checked_rebuild(self, sonar: SonarParams):
        name = type(self).__name__
        if not isinstance(sonar, SonarParams):
            raise TypeError(f"{name}: sonar must be a SonarParams, got "
                            f"{type(sonar).__name__}")
        if sonar.period != self._sonar.period:
            raise ValueError(f"{name}: sonar.period is fixed when the ring "
                             f"is built ({self._sonar.period:g} s)")
        if len(sonar.angles_deg) != len(self._sonar.angles_deg):
            raise ValueError(f"{name}: sonar.angles_deg: the ranges port was "
                             f"built for {len(self._sonar.angles_deg)} "
                             "sonars")
        return self._rebuilt(sonar)

    def _sample(self, context, discrete_state):
        discrete_state.set_value(self._ranges_state,
                                 self._read(context, self._twin(context)))


class SonarRing(SampledRing):
    """A sensor ring sampled periodically against a list of obstacles.

    .. pydrake_system::

        name: SonarRing
        input_ports:
        - pose
        output_ports:
        - ranges

    - ``pose`` [u, v, θ] (m, m, rad) of the robot's point P.
    - ``ranges`` [d_s1 .. d_sn] (m), one per sensor of ``sonar`` (8 for
      the paper's ring), in its order (the paper's: s1 looks left, s8
      right; eq. 13). Each is the distance from the body edge to the
      nearest obstacle along the beam, and exactly ``max_range`` (d_e) when
      nothing is within d_e, so that d_mi = d_e - d_si is 0 there.

    The ring samples once per ``sonar.period`` (and once at initialization,
    so the first planner step already has an echo); ``ranges`` holds the
    last sample. This system knows the obstacles; the planner only sees
    ``ranges``. For obstacles registered in a ``SceneGraph``, see
    ``SceneGraphSonarRing``.
    """

    def __init__(self, *, obstacles: typing.Sequence[Obstacle] = (),
                 sonar: SonarParams = None):
        super().__init__(sonar)
        self._obstacles = check_obstacles("SonarRing", obstacles)
        self._field = ObstacleField(self._obstacles)
        # Build the lookup grid (and load the compiled cast) now, not inside
        # the first simulated tick.
        self._field.candidates_near((0.0, 0.0), self._reach)
        self.measure((0.0, 0.0, 0.0))
        warm_up()  # the measure above casts nothing in open space

    @property
    def obstacle_field(self) -> ObstacleField:
        return self._field

    def measure(self, pose) -> np.ndarray:
        """The ranges the ring reads at ``pose`` (no Drake context needed).

        The ray ranges go to an array made for this call, never to one kept
        on the system: the compiled cast releases the GIL, and a shared
        buffer would be written by every thread simulating this ring."""
        candidates = self._field.candidates_near(pose, self._reach)
        if candidates is None:
            return self._no_echo.copy()
        g, near = self._geometry, candidates
        theta = pose[2]
        ray_ranges = cast_body_rays(
            pose[0], pose[1], math.cos(theta), math.sin(theta),
            g.origin_x, g.origin_y, g.dir_x, g.dir_y,
            near.start_x, near.start_y, near.span_x, near.span_y,
            near.center_x, near.center_y, near.radius_sq, self._max_range,
            np.empty(g.ray_count))
        return beam_minimum(ray_ranges, g.rays_per_beam,
                            np.empty(len(self._no_echo)))

    def _rebuilt(self, sonar: SonarParams):
        return SonarRing(obstacles=self._obstacles, sonar=sonar)

    def _read(self, context, ring) -> np.ndarray:
        return ring.measure(self._pose_input.Eval(context))
