"""Paper-style figures of simulated runs (Wai & Liu, Figs. 7-10).

Two kinds of figure:

- :func:`plot_trajectories`: one world with every start on it; obstacles
  filled, the path coloured by mode at every planner tick, the switches
  between *sustained* phases lettered a, b, c, ... as the paper's prose does,
  and the robot with its eight sonar rays drawn where each run starts and
  where it switches.
- :func:`plot_time_series`: one run against time; distance to the object,
  mode, wheel speeds against ±v_max and the eight sonar intensities.

While wrapping a corner the planner often flickers for one to five ticks
(0.1-0.5 s) between avoidance, self-rotation and tracking. The paper's
letters mark the changes a reader sees in the path, not these blips, so the
letters here mark switches between phases of at least ``min_phase``
(default :data:`MIN_PHASE` = 2 s) after shorter ones are merged into their
neighbours (:func:`sustained_phases`). The colours are not smoothed: every
tick is drawn in the mode that drove it.
"""

import dataclasses
import math
import os
import string
import sys
import time
import typing

import matplotlib

# The command line and `make run` need no display; in a notebook the inline
# backend has already been chosen and is kept.
if "matplotlib.pyplot" not in sys.modules and not os.environ.get(
        "MPLBACKEND"):
    matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import patches  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

from drake_adaptive.worlds.geometry import (  # noqa: E402
    Circle, ObstacleField, as_polygon_or_circle)
from drake_adaptive.mode import Mode  # noqa: E402

MIN_PHASE = 2.0
"""Shortest phase (s) whose start gets a letter; see the module docstring.
At the planner's pace (d_n/Δt = 0.04 m/s) 2 s is 0.08 m of path, under half
the robot's radius: a shorter phase is not a stretch one can see in a figure
of a 6 m world."""

TRACKING, AVOIDANCE, SELF_ROTATION = "tracking", "avoidance", "self-rotation"
PHASE_KINDS = (TRACKING, AVOIDANCE, SELF_ROTATION)

MODE_COLORS = {
    TRACKING: "#1f5fbf",       # blue
    AVOIDANCE: "#d9480f",      # orange-red
    SELF_ROTATION: "#2b9348",  # green
}
"""Path colour of each phase kind; shared with the Meshcat replay."""

OBSTACLE_FACE, OBSTACLE_EDGE = "#9aa0a6", "#3c4043"


def phase_kind(mode) -> str:
    """The kind a mode is drawn as. Both self-rotation senses are one kind;
    the one ``GOAL_REACHED`` tick at the end belongs to the tracking that
    brought the robot there."""
    mode = Mode(int(mode))
    if mode.is_self_rotation:
        return SELF_ROTATION
    if mode == Mode.OBSTACLE_AVOIDANCE:
        return AVOIDANCE
    return TRACKING


@dataclasses.dataclass
class Phase:
    """A stretch of samples ``[first, stop)`` drawn as one kind."""

    kind: str
    first: int
    stop: int
    t_start: float
    t_end: float

    @property
    def duration(self) -> float:
        return self.t_end - self.t_start


def _runs(kinds: typing.Sequence[str]) -> list[list]:
    """[kind, first, stop] of each maximal run of equal kinds."""
    runs = []
    for k, kind in enumerate(kinds):
        if runs and runs[-1][0] == kind:
            runs[-1][2] = k + 1
        else:
            runs.append([kind, k, k + 1])
    return runs


def sustained_phases(times, modes, *, min_duration: float = MIN_PHASE,
                     period: float = None) -> list[Phase]:
    """The run as phases of at least ``min_duration`` seconds.

    Sample k counts for ``period`` seconds (default: the spacing of
    ``times``). The shortest phase under ``min_duration`` is merged into its
    neighbours, again and again: into both when they are of one kind (a blip
    inside a phase), else into the longer one. Merging shortest first keeps
    a sustained phase that is broken by a few blips whole, rather than
    letting the blips eat it."""
    times = np.asarray(times, dtype=float)
    if not len(times):
        return []
    if period is None:
        period = float(np.median(np.diff(times))) if len(times) > 1 else 0.1
    runs = _runs([phase_kind(m) for m in modes])

    def duration(run):
        return (run[2] - run[1]) * period

    while len(runs) > 1:
        k = min(range(len(runs)), key=lambda i: (duration(runs[i]), i))
        if duration(runs[k]) >= min_duration - 1e-6 * period:
            break  # (the tolerance absorbs the rounding of the period)
        left = runs[k - 1] if k > 0 else None
        right = runs[k + 1] if k + 1 < len(runs) else None
        if left and right and left[0] == right[0]:
            left[2] = right[2]
            del runs[k:k + 2]
        elif right is None or (left and duration(left) >= duration(right)):
            left[2] = runs[k][2]
            del runs[k]
        else:
            right[1] = runs[k][1]
            del runs[k]
    # Sample k's mode drove the robot from times[k-1] to times[k].
    return [Phase(kind, first, stop, float(times[max(first - 1, 0)]),
                  float(times[stop - 1]))
            for kind, first, stop in runs]


@dataclasses.dataclass
class SwitchPoint:
    """Where a run passes from one sustained phase to the next."""

    letter: str
    start_index: int
    sample: int
    """Index of the pose where the old phase ended (the new phase's first
    mode drives the robot away from it)."""
    time: float
    before: str
    after: str


def _letters():
    for n in range(1, 4):
        for k in range(26 ** n):
            letters, m = "", k
            for _ in range(n):
                letters = string.ascii_lowercase[m % 26] + letters
                m //= 26
            yield letters


def switch_points(results, *, min_duration: float = MIN_PHASE
                  ) -> tuple[list[list[Phase]], list[SwitchPoint]]:
    """Phases of each result, and the switches lettered in order: through
    the first run, then on through the next (as the paper letters Fig. 8's
    two starts a, b then c)."""
    letters = _letters()
    all_phases, points = [], []
    for result in results:
        phases = sustained_phases(result.times, result.modes,
                                  min_duration=min_duration)
        all_phases.append(phases)
        for before, after in zip(phases, phases[1:]):
            sample = max(after.first - 1, 0)
            points.append(SwitchPoint(
                letter=next(letters), start_index=result.start_index,
                sample=sample, time=float(result.times[sample]),
                before=before.kind, after=after.kind))
    return all_phases, points


# ---------------------------------------------------------------- drawing


def draw_obstacles(ax, obstacles, **style):
    """Filled obstacles on ``ax``."""
    style = {"facecolor": OBSTACLE_FACE, "edgecolor": OBSTACLE_EDGE,
             "linewidth": 1.0, "zorder": 2, **style}
    for obstacle in obstacles:
        shape = as_polygon_or_circle(obstacle)
        if isinstance(shape, Circle):
            patch = patches.Circle(shape.center, shape.radius, **style)
        else:
            patch = patches.Polygon(shape.vertices, closed=True, **style)
        ax.add_patch(patch)


def draw_path(ax, poses, modes, *, linewidth=2.0, zorder=4):
    """The path, each tick's segment in the colour of the mode that drove it.

    Self-rotation turns the robot in place, so its segments have almost no
    length; its ticks are also drawn as dots so that no blip is hidden."""
    poses = np.asarray(poses)
    if len(poses) < 2:
        return
    kinds = [phase_kind(m) for m in modes[1:]]
    segments = np.stack([poses[:-1, :2], poses[1:, :2]], axis=1)
    ax.add_collection(LineCollection(
        segments, colors=[MODE_COLORS[k] for k in kinds],
        linewidths=linewidth, capstyle="round", zorder=zorder))
    turning = np.flatnonzero([k == SELF_ROTATION for k in kinds]) + 1
    if len(turning):
        ax.scatter(poses[turning, 0], poses[turning, 1], s=9,
                   color=MODE_COLORS[SELF_ROTATION], zorder=zorder + 0.5,
                   linewidths=0)


def draw_direction(ax, poses, modes, *, spacing=1.0, zorder=4.5):
    """Small arrowheads every ``spacing`` metres of path, in the direction
    of travel, so that runs that share a stretch can still be followed."""
    poses = np.asarray(poses)
    if len(poses) < 2:
        return
    steps = np.hypot(*np.diff(poses[:, :2], axis=0).T)
    travelled = np.concatenate(([0.0], np.cumsum(steps)))
    for mark in np.arange(spacing / 2.0, travelled[-1], spacing):
        k = int(np.searchsorted(travelled, mark))
        j = int(np.searchsorted(travelled, mark - 0.05))
        if k <= j or k >= len(poses):
            continue
        ax.annotate("", xy=poses[k, :2], xytext=poses[j, :2],
                    arrowprops=dict(arrowstyle="-|>,head_length=0.5,"
                                    "head_width=0.25", linewidth=0,
                                    color=MODE_COLORS[phase_kind(modes[k])],
                                    shrinkA=0, shrinkB=0), zorder=zorder)


def draw_robot(ax, pose, ranges, *, robot, sonar, zorder=6, alpha=1.0):
    """The body disk, a heading mark, and the eight sonar beams' centre
    lines as long as what each sonar read (dashed and faint: no echo)."""
    u, v, theta = (float(x) for x in pose[:3])
    radius = robot.body_radius
    # Unfilled, so that the path under the body stays visible.
    ax.add_patch(patches.Circle((u, v), radius, facecolor="none",
                                edgecolor="black", linewidth=1.0,
                                alpha=alpha, zorder=zorder))
    ax.plot([u, u + radius * math.cos(theta)],
            [v, v + radius * math.sin(theta)], color="black", linewidth=1.2,
            alpha=alpha, zorder=zorder + 0.2, solid_capstyle="round")
    for angle_deg, reading in zip(sonar.angles_deg, ranges):
        # Paper angles are clockwise-positive (sonar.py).
        beam = theta - math.radians(angle_deg)
        c, s = math.cos(beam), math.sin(beam)
        u0, v0 = u + sonar.mount_radius * c, v + sonar.mount_radius * s
        echo = reading < sonar.max_range - 1e-9
        ax.plot([u0, u0 + reading * c], [v0, v0 + reading * s],
                color="#7b2cbf" if echo else "#9e9e9e",
                linewidth=0.9 if echo else 0.6,
                linestyle="-" if echo else (0, (2, 2)),
                alpha=alpha * (0.95 if echo else 0.7), zorder=zorder - 0.1)
        if echo:
            ax.plot(u0 + reading * c, v0 + reading * s, marker="o",
                    markersize=2.0, color="#7b2cbf", alpha=alpha,
                    zorder=zorder - 0.1)


def _workspace(scenario, results):
    if len(scenario.workspace) == 4:
        return scenario.workspace
    field = ObstacleField(scenario.obstacles)
    points = [np.asarray(scenario.goal)[None], np.asarray(
        [s[:2] for s in scenario.starts])]
    points += [r.poses[:, :2] for r in results]
    if not field.empty:
        u0, v0, u1, v1 = field.bounds()
        points.append(np.array([[u0, v0], [u1, v1]]))
    stacked = np.vstack(points)
    low, high = stacked.min(axis=0) - 0.5, stacked.max(axis=0) + 0.5
    return [low[0], low[1], high[0], high[1]]


def _label_spot(point, field, paths, taken, bounds, *, distance=0.42):
    """Where to put a letter near ``point``: of 24 directions the one whose
    spot is farthest from obstacles, every path, the other letters and the
    edge of the axes."""
    best, best_score = None, -math.inf
    u0, v0, u1, v1 = bounds
    for k in range(24):
        a = 2.0 * math.pi * k / 24.0
        spot = np.array([point[0] + distance * math.cos(a),
                         point[1] + distance * math.sin(a)])
        score = min(0.6, field.signed_distance(spot)) if not (
            field.empty) else 0.6
        score = min(score, spot[0] - u0 - 0.1, u1 - spot[0] - 0.1,
                    spot[1] - v0 - 0.1, v1 - spot[1] - 0.1)
        for path in paths:
            score = min(score, float(np.min(np.hypot(
                path[:, 0] - spot[0], path[:, 1] - spot[1]))))
        for other in taken:
            score = min(score, 0.5 * float(np.hypot(*(other - spot))))
        if score > best_score:
            best, best_score = spot, score
    return best


def _sequence_text(scenario, results, phases, points) -> str:
    lines = []
    by_start = {}
    for p in points:
        by_start.setdefault(p.start_index, []).append(p)
    for result, run_phases in zip(results, phases):
        k = result.start_index
        u, v = scenario.starts[k][:2]
        lines.append(f"S{k + 1} ({u:g}, {v:g}): {result.outcome}, "
                     f"{result.sim_time:.0f} s")
        # As the paper's prose: "moves by <mode> from <x> to <y>".
        ends = [f"S{k + 1}"] + [p.letter for p in by_start.get(k, [])]
        last = "object" if result.outcome == "reached" else "end"
        for here, there, phase in zip(ends, ends[1:] + [last], run_phases):
            lines.append(f"  {here + '→' + there:<10}{phase.kind:<14}"
                         f"{phase.t_start:4.0f}–{phase.t_end:.0f} s")
    return "\n".join(lines)


def plot_trajectories(scenario, results, *, min_phase: float = MIN_PHASE,
                      title: str = None, fig=None):
    """A figure of ``scenario`` with the runs in ``results`` (one per start,
    any subset, in start order). Returns the figure."""
    results = sorted(results, key=lambda r: r.start_index)
    fig = fig or plt.figure(figsize=(11.0, 7.4))
    grid = fig.add_gridspec(1, 2, width_ratios=[3.0, 1.35], wspace=0.03,
                            left=0.06, right=0.995, top=0.94, bottom=0.07)
    ax = fig.add_subplot(grid[0])
    side = fig.add_subplot(grid[1])
    side.axis("off")
    field = ObstacleField(scenario.obstacles)
    phases, points = switch_points(results, min_duration=min_phase)

    bounds = _workspace(scenario, results)
    draw_obstacles(ax, scenario.obstacles)
    for result in results:
        draw_path(ax, result.poses, result.modes)
        draw_direction(ax, result.poses, result.modes)
    # The robot where each run starts and where each lettered switch is.
    snapshots = [(r, 0) for r in results]
    by_start = {r.start_index: r for r in results}
    snapshots += [(by_start[p.start_index], p.sample) for p in points]
    drawn = []
    for result, k in snapshots:
        # Switches close together (a corner wrapped in several phases)
        # would stack outlines into a blot: one robot per spot.
        here = result.poses[k, :2]
        if any(np.hypot(*(here - other)) < 0.3 for other in drawn):
            continue
        drawn.append(here)
        draw_robot(ax, result.poses[k], result.ranges[k],
                   robot=scenario.robot, sonar=scenario.sonar, alpha=0.9)
    start_labels = []
    for result in results:
        u, v = result.start[:2]
        ax.plot(u, v, marker="s", markersize=7, color="black", zorder=8)
        spot = _label_spot((u, v), field, [], [], bounds, distance=0.38)
        start_labels.append(spot)
        ax.annotate(f"S{result.start_index + 1}", (u, v), xytext=spot,
                    ha="center", va="center", fontsize=10,
                    fontweight="bold", zorder=9)
    ax.plot(*scenario.goal, marker="*", markersize=17, color="#ffd60a",
            markeredgecolor="black", zorder=8)
    paths = [r.poses[:, :2] for r in results]
    taken = [np.asarray(r.start[:2]) + 0.0 for r in results] + start_labels
    for p in points:
        where = by_start[p.start_index].poses[p.sample, :2]
        spot = _label_spot(where, field, paths, taken, bounds)
        taken.append(spot)
        ax.annotate(p.letter, where, xytext=spot, ha="center", va="center",
                    fontsize=11, fontweight="bold", zorder=10,
                    bbox=dict(boxstyle="circle,pad=0.18", facecolor="white",
                              edgecolor="black", linewidth=0.8),
                    arrowprops=dict(arrowstyle="-", linewidth=0.8,
                                    shrinkA=0, shrinkB=2))
    u0, v0, u1, v1 = bounds
    ax.set_xlim(u0, u1)
    ax.set_ylim(v0, v1)
    ax.set_aspect("equal")
    ax.set_xlabel("u (m)")
    ax.set_ylabel("v (m)")
    ax.grid(True, color="#e0e0e0", linewidth=0.6, zorder=0)
    ax.set_axisbelow(True)
    ax.set_title(title or _title(scenario), fontsize=12, loc="left")

    handles = [
        Line2D([], [], color=MODE_COLORS[TRACKING], lw=2.5,
               label="motion tracking"),
        Line2D([], [], color=MODE_COLORS[AVOIDANCE], lw=2.5,
               label="obstacle avoidance"),
        Line2D([], [], color=MODE_COLORS[SELF_ROTATION], lw=2.5,
               marker="o", markersize=4, label="self-rotation (dots: in place)"),
        patches.Patch(facecolor=OBSTACLE_FACE, edgecolor=OBSTACLE_EDGE,
                      label="obstacle"),
        Line2D([], [], color="black", marker="s", lw=0, markersize=7,
               label="start S1, S2, …"),
        Line2D([], [], color="#ffd60a", markeredgecolor="black", marker="*",
               lw=0, markersize=14, label=f"object {tuple(scenario.goal)}"),
        Line2D([], [], color="black", marker="o", markerfacecolor="white",
               lw=0, markersize=11, label="robot (0.2 m) at start, switch"),
        Line2D([], [], color="#7b2cbf", lw=1.0, label="sonar echo (range)"),
        Line2D([], [], color="#9e9e9e", lw=0.8, linestyle=(0, (2, 2)),
               label=f"sonar, no echo (d_e = {scenario.sonar.max_range:g} m)"),
        Line2D([], [], color="black", marker="$a$", lw=0, markersize=9,
               label=f"switch between phases ≥ {min_phase:g} s"),
    ]
    side.legend(handles=handles, loc="upper left", fontsize=8.5,
                frameon=False, borderaxespad=0.0, handlelength=2.2)
    side.text(0.0, 0.49, _sequence_text(scenario, results, phases, points),
              transform=side.transAxes, va="top", ha="left",
              family="monospace", fontsize=8)
    side.text(0.0, 0.0, (
        f"Path coloured by mode at every planner tick.\nLetters mark "
        f"switches between phases of at least {min_phase:g} s;\nshorter "
        f"blips (corner wrapping) are coloured\nbut not lettered."),
        transform=side.transAxes, va="bottom", ha="left", fontsize=7.5,
        color="#444444")
    return fig


# The paper's captions ("Numerical simulations of adaptive path-planning
# control due to ... placed in the workspace"), by scenario-name prefix.
_PAPER_FIGURES = {
    "fig7": ("Fig. 7", "four square obstacles"),
    "fig8": ("Fig. 8", "U-shape obstacles"),
    "fig9": ("Fig. 9", "cluttered maze"),
    "fig10": ("Fig. 10", "obstacles with different shape"),
}


def _title(scenario) -> str:
    paper = _PAPER_FIGURES.get(scenario.name.split("_")[0])
    goal = f"object ({scenario.goal[0]:g}, {scenario.goal[1]:g})"
    if paper:
        return (f"{paper[0]}: {paper[1]} (layout rebuilt from the text), "
                f"{goal}")
    return f"{scenario.name}: {goal}"


def plot_time_series(scenario, result, *, min_phase: float = MIN_PHASE,
                     fig=None):
    """One run against time: d_ro, mode, wheel speeds and the sonar
    intensities d_mi = d_e - d_si. Returns the figure."""
    fig = fig or plt.figure(figsize=(10.5, 9.0))
    axes = fig.subplots(4, 1, sharex=True, gridspec_kw=dict(
        height_ratios=[1.0, 0.8, 1.0, 1.1], hspace=0.12))
    fig.subplots_adjust(left=0.1, right=0.88, top=0.94, bottom=0.06)
    t = result.times
    goal = np.asarray(scenario.goal)
    d_ro = np.hypot(result.poses[:, 0] - goal[0],
                    result.poses[:, 1] - goal[1])
    _, points = switch_points([result], min_duration=min_phase)
    u, v = result.start[:2]
    fig.suptitle(f"{scenario.name}, start S{result.start_index + 1} "
                 f"({u:g}, {v:g}): {result.outcome} at "
                 f"t = {result.sim_time:.1f} s", fontsize=12)

    ax = axes[0]
    ax.plot(t, d_ro, color="black", linewidth=1.2)
    ax.set_ylabel("d_ro (m)")
    ax.set_ylim(bottom=0.0)

    ax = axes[1]
    rows = [Mode.MOTION_TRACKING, Mode.OBSTACLE_AVOIDANCE,
            Mode.SELF_ROTATION_CW, Mode.SELF_ROTATION_CCW]
    period = float(np.median(np.diff(t))) if len(t) > 1 else 0.1
    for row, mode in enumerate(rows):
        spans = [(t[first] - period, (stop - first) * period)
                 for kind, first, stop in _runs(
                     [int(m) == int(mode) for m in result.modes]) if kind]
        ax.broken_barh(spans, (row - 0.35, 0.7),
                       facecolors=MODE_COLORS[phase_kind(mode)])
    ax.set_yticks(range(len(rows)), ["tracking", "avoidance",
                                     "self-rot. CW", "self-rot. CCW"])
    ax.set_ylim(len(rows) - 0.5, -0.5)
    ax.set_ylabel("mode")

    ax = axes[2]
    v_max = scenario.robot.v_max
    ax.plot(t, result.wheel_velocities[:, 0], color="#c1121f",
            linewidth=0.9, label="v_r")
    ax.plot(t, result.wheel_velocities[:, 1], color="#1d3557",
            linewidth=0.9, label="v_l")
    for bound in (v_max, -v_max):
        ax.axhline(bound, color="#666666", linestyle="--", linewidth=0.8)
    ax.text(1.005, (v_max + 1.2 * v_max) / (2.4 * v_max), f"+v_max",
            transform=ax.transAxes, fontsize=8, va="center")
    ax.text(1.005, (0.2 * v_max) / (2.4 * v_max), f"−v_max",
            transform=ax.transAxes, fontsize=8, va="center")
    ax.set_ylim(-1.2 * v_max, 1.2 * v_max)
    ax.set_ylabel("wheel speed (m/s)")
    ax.legend(loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize=8,
              frameon=False, handlelength=1.2)

    ax = axes[3]
    intensity = scenario.sonar.max_range - np.asarray(result.ranges)
    image = ax.imshow(
        intensity.T, aspect="auto", interpolation="nearest", cmap="magma_r",
        vmin=0.0, vmax=scenario.sonar.max_range,
        extent=(t[0] - period, t[-1], intensity.shape[1] + 0.5, 0.5))
    ax.set_yticks(range(1, intensity.shape[1] + 1),
                  [f"s{i}" for i in range(1, intensity.shape[1] + 1)])
    ax.set_ylabel("sonar")
    ax.set_xlabel("t (s)")
    # The colour bar gets its own axes so that the four time axes stay
    # aligned.
    box = ax.get_position()
    bar = fig.colorbar(image, cax=fig.add_axes(
        (box.x1 + 0.012, box.y0, 0.015, box.height)))
    bar.set_label("d_mi = d_e − d_si (m)", fontsize=8)
    for ax in axes:
        ax.grid(True, axis="x", color="#e0e0e0", linewidth=0.6)
        ax.set_axisbelow(True)
        for p in points:
            ax.axvline(p.time, color="black", linestyle=":", linewidth=0.9)
    for p in points:
        axes[0].annotate(p.letter, (p.time, 1.0),
                         xycoords=("data", "axes fraction"),
                         xytext=(0, 3), textcoords="offset points",
                         ha="center", va="bottom", fontweight="bold")
    axes[-1].set_xlim(t[0] - period, t[-1])
    return fig


def write_scenario_figures(jobs, results, out_dir, *, formats=("png",),
                           min_phase: float = MIN_PHASE,
                           progress=True) -> list[str]:
    """For each scenario in ``jobs`` (a list of (scenario, start_index)
    matching ``results``): ``<name>.png`` with all its runs, and
    ``<name>_s<K>_series.png`` for each run. Returns the paths written."""
    os.makedirs(out_dir, exist_ok=True)
    groups = {}
    for (scenario, _), result in zip(jobs, results):
        groups.setdefault(scenario.name, (scenario, []))[1].append(result)
    written = []
    for name, (scenario, runs) in groups.items():
        began = time.perf_counter()
        figures = [(name, plot_trajectories(scenario, runs,
                                            min_phase=min_phase))]
        for r in runs:
            figures.append((f"{name}_s{r.start_index + 1}_series",
                            plot_time_series(scenario, r,
                                             min_phase=min_phase)))
        for stem, fig in figures:
            for fmt in formats:
                path = os.path.join(out_dir, f"{stem}.{fmt}")
                fig.savefig(path, dpi=130)
                written.append(path)
            plt.close(fig)
        if progress:
            print(f"wrote {os.path.join(out_dir, name)}.png and "
                  f"{len(runs)} time series "
                  f"({time.perf_counter() - began:.1f} s)", file=sys.stderr,
                  flush=True)
    return written
