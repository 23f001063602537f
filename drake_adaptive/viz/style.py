"""What the figures and the Meshcat replay share: the colour of each kind
of phase, of obstacles and of sonar echoes, the line style of each start,
and how numbers are written on a figure."""

import math

TRACKING, AVOIDANCE, SELF_ROTATION = "tracking", "avoidance", "self-rotation"
PHASE_KINDS = (TRACKING, AVOIDANCE, SELF_ROTATION)

MODE_COLORS = {
    TRACKING: "#1f5fbf",       # blue
    AVOIDANCE: "#d9480f",      # orange-red
    SELF_ROTATION: "#2b9348",  # green
}
"""Path colour of each phase kind, in the figures and the replay."""

MODE_LABELS = {
    TRACKING: "motion tracking",
    AVOIDANCE: "obstacle avoidance",
    SELF_ROTATION: "self-rotation",
}

OBSTACLE_FACE, OBSTACLE_EDGE = "#9aa0a6", "#3c4043"

ECHO_COLOR, NO_ECHO_COLOR = "#7b2cbf", "#9e9e9e"
"""Sonar echoes are purple, a colour no mode uses, so that a ray is never
read as a stretch of avoidance."""

START_STYLES = (
    dict(linestyle="solid", linewidth=4.0),
    dict(linestyle=(0, (3.0, 1.5)), linewidth=1.6),
    dict(linestyle=(0, (1.0, 1.2)), linewidth=1.6),
    dict(linestyle=(0, (5.0, 1.2, 1.0, 1.2)), linewidth=1.6),
)
"""Line style of start S1, S2, ... (cycled). S1 is drawn thick and solid
underneath; the later starts thinner, broken, on a white casing and on
top: where two runs share a stretch one sees S1's colour on both sides of
a white-gapped line."""


def start_style(start_index: int) -> dict:
    """Matplotlib line style of the run from start ``start_index``
    (0-based)."""
    return START_STYLES[start_index % len(START_STYLES)]


def number(x, digits: int = 2) -> str:
    """``x`` rounded to ``digits`` decimals without trailing zeros: 2.42,
    1.05, 3, -0.5 — never the 17 digits of a float's repr."""
    x = float(x)
    if not math.isfinite(x):
        return str(x)
    text = f"{x:.{digits}f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def point(p, digits: int = 2) -> str:
    """A point as ``(u, v)`` with :func:`number`'s rounding."""
    return "(" + ", ".join(number(x, digits) for x in p) + ")"
