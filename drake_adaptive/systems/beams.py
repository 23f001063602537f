"""Where the ring's sensors sit and look: the one home of the paper-to-world
beam convention, used by the sonar models, the planner, the figures and the
animation.

The paper's sonar angles θ_si (eq. 13) are positive *clockwise* from the
heading, so s1 = -90° looks left. The world frame is CCW-positive: the
centre line of beam i points at θ - θ_si, and the sonar sits on that line
at ``mount_radius`` from the robot's point P.
"""

import functools
import math

import numpy as np

from drake_adaptive.params import SonarParams


def body_beam_angle(angle_deg: float) -> float:
    """The CCW-positive body-frame direction (rad) of a beam whose paper
    angle θ_si is ``angle_deg`` (clockwise-positive, eq. 13)."""
    return -math.radians(angle_deg)


@functools.lru_cache(maxsize=64)
def _beam_angles(angles_deg: tuple) -> tuple:
    # The planners ask for the beams several times a step (building
    # this array from the degrees was a visible part of one): computed
    # once per ring. The cached array is read-only, so no caller can change
    # another's.
    angles = tuple(body_beam_angle(a) for a in angles_deg)
    array = np.array(angles, dtype=float)
    array.flags.writeable = False
    return angles, array


class _Key(tuple):
    """A ring's angles as a tuple that hashes once (a 720-beam ring's
    tuple took longer to hash than the rule that asked for it)."""

    def __new__(cls, items):
        key = super().__new__(cls, items)
        key._hash = tuple.__hash__(key)
        return key

    def __hash__(self):
        return self._hash


_KEYS = {}


def angles_key(sonar: SonarParams) -> tuple:
    """``tuple(sonar.angles_deg)``, the same object while the angles stay
    as they are: the key of every per-ring cache (beams, the rules' ring
    layout, the echo map's ring).

    Found by the list's identity and then compared with the copy kept
    (element by element, the same float objects: quick), so a list
    changed in place or a new list at a reused address gets its own
    key."""
    angles = sonar.angles_deg
    hit = _KEYS.get(id(angles))
    if hit is not None and hit[0] == angles:
        return hit[1]
    if len(_KEYS) >= 256:
        _KEYS.clear()
    key = _Key(angles)
    # The copy holds the same float objects as the list: comparing them
    # is quick while the list is unchanged.
    _KEYS[id(angles)] = (list(angles), key)
    return key


def body_beam_angle_list(sonar: SonarParams) -> tuple:
    """:func:`body_beam_angles` as a tuple of Python floats (the same
    values): for loops in Python, where a NumPy scalar costs more."""
    return _beam_angles(angles_key(sonar))[0]


def body_beam_angles(sonar: SonarParams) -> np.ndarray:
    """The body-frame direction (rad, CCW-positive) of every beam's centre
    line, in the paper's sensor order (read-only)."""
    return _beam_angles(angles_key(sonar))[1]


def world_beam_angles(theta: float, sonar: SonarParams) -> np.ndarray:
    """The world direction (rad) of every beam's centre line for a robot
    heading ``theta``: θ - θ_si."""
    return theta + body_beam_angles(sonar)


def mount_points(pose, sonar: SonarParams) -> np.ndarray:
    """(n, 2): the world position of every sonar for ``pose`` [u, v, θ]."""
    angles = world_beam_angles(float(pose[2]), sonar)
    points = np.empty((len(angles), 2))
    points[:, 0] = pose[0] + sonar.mount_radius * np.cos(angles)
    points[:, 1] = pose[1] + sonar.mount_radius * np.sin(angles)
    return points


def echo_points(pose, ranges, sonar: SonarParams) -> np.ndarray:
    """(n, 2): where each beam's centre line ends for the readings
    ``ranges`` (a range is measured from the sonar, on the body edge)."""
    angles = world_beam_angles(float(pose[2]), sonar)
    reach = sonar.mount_radius + np.asarray(ranges, dtype=float)
    points = np.empty((len(angles), 2))
    points[:, 0] = pose[0] + reach * np.cos(angles)
    points[:, 1] = pose[1] + reach * np.sin(angles)
    return points
