"""Former home of the figures, kept so that old imports still work.

The phase analysis is in :mod:`drake_adaptive.viz.phases`, the drawing in
:mod:`drake_adaptive.viz.figures`, the shared colours in
:mod:`drake_adaptive.viz.style`; import from those.
"""

from drake_adaptive.viz.figures import (  # noqa: F401
    clearances, draw_direction, draw_obstacles, draw_path, draw_robot,
    plot_time_series, plot_trajectories, plt, write_scenario_figures)
from drake_adaptive.viz.phases import (  # noqa: F401
    MIN_PHASE, Phase, SwitchPoint, phase_kind, run_switches,
    sustained_phases, switch_points)
from drake_adaptive.viz.style import (  # noqa: F401
    AVOIDANCE, MODE_COLORS, OBSTACLE_EDGE, OBSTACLE_FACE, PHASE_KINDS,
    SELF_ROTATION, TRACKING)
