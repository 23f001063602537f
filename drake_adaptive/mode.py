"""The planner's operating modes (section III of Wai & Liu)."""

import enum


class Mode(enum.IntEnum):
    """What the planner is doing during one control period.

    The integer value is what travels on the planner's ``mode`` output port.
    The paper's ``Flag`` maps as ``Flag=1`` -> ``MOTION_TRACKING`` and
    ``Flag=0`` -> ``OBSTACLE_AVOIDANCE``; the paper has no code for the other
    three, which are this package's own.
    """

    MOTION_TRACKING = 0
    """Head straight for the object (eqs. 4-6)."""
    OBSTACLE_AVOIDANCE = 1
    """Follow the obstacle boundary (eqs. 7-10)."""
    SELF_ROTATION_CW = 2
    """Turn in place clockwise to find a lost obstacle again (eq. 11)."""
    SELF_ROTATION_CCW = 3
    """Turn in place counterclockwise to find a lost obstacle (eq. 12)."""
    GOAL_REACHED = 4
    """Within the goal tolerance of the object: stand still."""

    @property
    def is_self_rotation(self) -> bool:
        return self in (Mode.SELF_ROTATION_CW, Mode.SELF_ROTATION_CCW)
