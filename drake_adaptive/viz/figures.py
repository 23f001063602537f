"""Paper-style figures of simulated runs (Wai & Liu, Figs. 7-10).

Two kinds of figure:

- :func:`plot_trajectories`: one world with every start on it; obstacles
  filled, the path coloured by mode at every planner tick (one line style
  per start), the switches between *sustained* phases named ``S1 a``,
  ``S1 b``, ... (:mod:`drake_adaptive.viz.phases`), and the robot with its
  eight sonar beams drawn where each run starts and where it switches.
- :func:`plot_time_series`: one run against time; distance to the object,
  clearance, mode, wheel speeds against ±v_max and the eight sonar
  intensities.

The colours are not smoothed: every tick is drawn in the mode that drove
it. Every beam is drawn through :mod:`drake_adaptive.systems.beams`, the one
home of the paper-to-world beam convention.
"""

import math
import os
import sys
import time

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

from drake_adaptive.mode import Mode  # noqa: E402
from drake_adaptive.systems.beams import echo_points, mount_points  # noqa
from drake_adaptive.viz.phases import (  # noqa: E402
    MIN_PHASE, phase_kind, run_switches, runs_of, start_label,
    switch_points)
from drake_adaptive.viz.outputs import made_by_text  # noqa: E402
from drake_adaptive.viz.style import (  # noqa: E402
    AVOIDANCE, ECHO_COLOR, MODE_COLORS, MODE_LABELS, NO_ECHO_COLOR,
    OBSTACLE_EDGE, OBSTACLE_FACE, SELF_ROTATION, TRACKING, number, point,
    start_style)
from drake_adaptive.geometry.obstacles import (  # noqa: E402
    Circle, ObstacleField, as_polygon_or_circle)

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


def draw_path(ax, poses, modes, *, linewidth=2.0, linestyle="solid",
              zorder=4):
    """The path, each tick's segment in the colour of the mode that drove it.

    Self-rotation turns the robot in place, so its segments have almost no
    length; its ticks are also drawn as dots so that no blip is hidden."""
    poses = np.asarray(poses)
    if len(poses) < 2:
        return
    kinds = [phase_kind(m) for m in modes[1:]]
    segments = np.stack([poses[:-1, :2], poses[1:, :2]], axis=1)
    # One collection per stretch of one kind, so that a dashed start keeps
    # its dash pattern along the stretch instead of restarting each tick.
    for kind, first, stop in runs_of(kinds):
        if linestyle != "solid":
            # A white casing under a broken line: its gaps show white, also
            # where it runs over another start's path of the same colour.
            ax.add_collection(LineCollection(
                [np.vstack([segments[first:stop, 0],
                            segments[stop - 1, 1:]])],
                colors=["white"], linewidths=linewidth, zorder=zorder))
        ax.add_collection(LineCollection(
            [np.vstack([segments[first:stop, 0], segments[stop - 1, 1:]])],
            colors=[MODE_COLORS[kind]], linewidths=linewidth,
            linestyles=[linestyle], capstyle="butt", zorder=zorder,
            gid=f"path-{kind}"))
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
    lines from each sonar as long as what it read (dashed and faint: no
    echo). Returns the eight beam lines, in the paper's sensor order."""
    u, v, theta = (float(x) for x in pose[:3])
    radius = robot.body_radius
    # Unfilled, so that the path under the body stays visible.
    ax.add_patch(patches.Circle((u, v), radius, facecolor="none",
                                edgecolor="black", linewidth=1.0,
                                alpha=alpha, zorder=zorder))
    ax.plot([u, u + radius * math.cos(theta)],
            [v, v + radius * math.sin(theta)], color="black", linewidth=1.2,
            alpha=alpha, zorder=zorder + 0.2, solid_capstyle="round")
    starts = mount_points(pose, sonar)
    ends = echo_points(pose, ranges, sonar)
    beams = []
    for i, (a, b, reading) in enumerate(zip(starts, ends, ranges)):
        echo = reading < sonar.max_range - 1e-9
        (line,) = ax.plot(
            [a[0], b[0]], [a[1], b[1]],
            color=ECHO_COLOR if echo else NO_ECHO_COLOR,
            linewidth=0.9 if echo else 0.6,
            linestyle="-" if echo else (0, (2, 2)),
            alpha=alpha * (0.95 if echo else 0.7), zorder=zorder - 0.1,
            gid=f"sonar-s{i + 1}")
        beams.append(line)
        if echo:
            ax.plot(b[0], b[1], marker="o", markersize=2.0,
                    color=ECHO_COLOR, alpha=alpha, zorder=zorder - 0.1)
    return beams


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


class _LabelPlacer:
    """Places the labels of a trajectory figure, each as a box of its
    rendered size in metres, clear of the paths, the obstacles, the robots
    drawn, the markers, the edge of the axes and the labels already placed.

    Of 24 directions at growing distances from the point it labels, a label
    takes the nearest spot whose box keeps ``CLEAR`` metres from all of
    them, and no leader line crosses another; where none does (a crowded
    corner), the spot with the most clearance. Scoring a point per label
    (the first version) let boxes of a crowded corner (Fig. 7 around
    (3.6-4, 2.2-2.8)) overlap each other and the paths."""

    CLEAR = 0.06
    DIRECTIONS = 24

    def __init__(self, ax, field, paths, disks, markers, bounds, rays=()):
        self._ax = ax
        self._field = field
        # The echo rays drawn (sonar to echo), as points 2 cm apart: a box
        # over one hid the echo it labels the neighbourhood of (Fig. 10's
        # S1 d).
        lines = [np.linspace(a, b, max(2, int(np.hypot(*(b - a)) / 0.02)))
                 for a, b in rays]
        paths = list(paths) + lines
        self._paths = np.vstack(paths) if paths else np.zeros((0, 2))
        self._disks = list(disks)  # (center, radius)
        self._markers = [np.asarray(m, dtype=float) for m in markers]
        self._bounds = bounds
        self._boxes = []    # (center, half sizes)
        self._leaders = []  # (from, to)
        ax.apply_aspect()
        to_display = ax.transData.transform
        self._px_per_m = abs(to_display((1.0, 0.0))[0]
                             - to_display((0.0, 0.0))[0])

    def size(self, artist) -> np.ndarray:
        """The half width and half height (m) of ``artist`` as drawn."""
        renderer = self._ax.figure.canvas.get_renderer()
        patch = getattr(artist, "get_bbox_patch", lambda: None)()
        if patch is not None:
            artist.update_bbox_position_size(renderer)
            extent = patch.get_window_extent(renderer)
        else:
            extent = artist.get_window_extent(renderer)
        return 0.5 * np.array([extent.width, extent.height]) / self._px_per_m

    def _gap(self, center, half) -> float:
        """Clearance (m) of the box from everything already on the axes."""
        low, high = center - half, center + half
        gaps = [low[0] - self._bounds[0], self._bounds[2] - high[0],
                low[1] - self._bounds[1], self._bounds[3] - high[1]]

        def to_box(points):
            points = np.atleast_2d(points)
            d = np.maximum(np.abs(points - center) - half, 0.0)
            return np.hypot(d[:, 0], d[:, 1])
        if len(self._paths):
            gaps.append(float(to_box(self._paths).min()))
        for c, r in self._disks:
            gaps.append(float(to_box(c)[0]) - r)
        for m in self._markers:
            gaps.append(float(to_box(m)[0]) - 0.08)
        for c, h in self._boxes:
            d = np.maximum(np.abs(c - center) - (h + half), 0.0)
            gaps.append(float(np.hypot(*d)))
        if not self._field.empty:
            corners = np.array([[sx, sy] for sx in (-1, 0, 1)
                                for sy in (-1, 0, 1)]) * half + center
            gaps.append(float(self._field.signed_distances(corners).min()))
        return min(gaps)

    def _crosses(self, a, b) -> bool:
        """Whether the leader from ``a`` to ``b`` crosses another leader or
        passes over a marker (a start, the object)."""
        ab = b - a
        for m in self._markers:
            s = np.clip(np.dot(m - a, ab) / max(np.dot(ab, ab), 1e-12),
                        0.0, 1.0)
            if np.hypot(*(a + s * ab - m)) < 0.1 and np.hypot(*(a - m)) > 0.1:
                return True

        def side(p, q, r):
            return np.sign((q[0] - p[0]) * (r[1] - p[1])
                           - (q[1] - p[1]) * (r[0] - p[0]))
        for c, d in self._leaders:
            if (side(a, b, c) * side(a, b, d) < 0
                    and side(c, d, a) * side(c, d, b) < 0):
                return True
        # Through a robot drawn elsewhere, or another label's box: Fig. 7's
        # cluster at (3.7, 2.6) had leaders over three bodies.
        for c, r in self._disks:
            if np.hypot(*(a - c)) > r and self._near(a, b, c) < 0.9 * r:
                return True
        for c, h in self._boxes:
            samples = a + np.linspace(0.0, 1.0, 12)[:, None] * ab
            if (np.abs(samples - c) < h).all(axis=1).any():
                return True
        return False

    @staticmethod
    def _near(a, b, point) -> float:
        """Distance from ``point`` to the segment ``a``-``b``."""
        ab = b - a
        s = np.clip(np.dot(point - a, ab) / max(np.dot(ab, ab), 1e-12),
                    0.0, 1.0)
        return float(np.hypot(*(a + s * ab - point)))

    def place(self, point_, half, *, distances=(0.35, 0.5, 0.65, 0.8, 1.0,
                                                 1.25, 1.5), leader=True):
        """The centre of the box of half sizes ``half`` labelling
        ``point_``; the box is then taken."""
        point_ = np.asarray(point_, dtype=float)
        best, best_gap = None, -math.inf
        for distance in distances:
            for k in range(self.DIRECTIONS):
                a = 2.0 * math.pi * k / self.DIRECTIONS
                spot = point_ + distance * np.array([math.cos(a),
                                                     math.sin(a)])
                gap = self._gap(spot, half)
                if leader and self._crosses(point_, spot):
                    gap -= 1.0
                if gap > best_gap:
                    best, best_gap = spot, gap
            # The nearest ring with a clear spot wins; in it, the clearest.
            if best_gap >= self.CLEAR:
                break
        self._boxes.append((best, np.asarray(half)))
        if leader:
            self._leaders.append((point_, best))
        return best


# The paper's captions ("Numerical simulations of adaptive path-planning
# control due to ... placed in the workspace"), by scenario-name prefix,
# and, where its prose letters the path, the paper's letter for each of our
# switches of each start (0-based start index -> letters in order).
_PAPER_FIGURES = {
    "fig7": ("Fig. 7", "four square obstacles", {}),
    "fig8": ("Fig. 8", "U-shape obstacles", {0: "ab", 1: "c"}),
    # The paper's a is a turn inside avoidance, not a mode switch: its
    # b..f are our a..e.
    "fig9": ("Fig. 9", "cluttered maze", {0: "bcdef"}),
    "fig10": ("Fig. 10", "obstacles with different shape", {}),
}


def _paper(scenario):
    return _PAPER_FIGURES.get(scenario.name.split("_")[0])


def paper_letters(scenario, points) -> dict:
    """Our switch label -> the paper's letter, for the paper worlds whose
    prose letters the path, where the run has as many switches as the
    paper's prose (else that run maps nothing)."""
    paper = _paper(scenario)
    if not paper:
        return {}
    mapping = {}
    by_start = {}
    for p in points:
        by_start.setdefault(p.start_index, []).append(p)
    for start, ours in by_start.items():
        theirs = paper[2].get(start)
        if theirs and len(theirs) == len(ours):
            mapping.update({p.label: t for p, t in zip(ours, theirs)})
    return mapping


def _sequence_text(scenario, results, phases, points, mapping) -> str:
    lines = []
    by_start = {}
    for p in points:
        by_start.setdefault(p.start_index, []).append(p)
    for result, run_phases in zip(results, phases):
        k = result.start_index
        name = start_label(k)
        clearance = ("" if not math.isfinite(result.min_clearance) else
                     f", min clearance {number(result.min_clearance, 3)} m")
        lines.append(f"{name} {point(scenario.starts[k][:2])}: "
                     f"{result.outcome}, {result.sim_time:.0f} s"
                     f"{clearance}")
        # As the paper's prose: "moves by <mode> from <x> to <y>".
        ends = [name] + [p.label for p in by_start.get(k, [])]
        last = "object" if result.outcome == "reached" else "end"
        for here, there, phase in zip(ends, ends[1:] + [last], run_phases):
            step = f"{here}→{there}"
            paper = f" (paper {mapping[there]})" if there in mapping else ""
            lines.append(f"  {step:<12}{phase.kind:<14}"
                         f"{phase.t_start:4.0f}–{phase.t_end:.0f} s{paper}")
    return "\n".join(lines)


def _mapping_note(scenario, mapping) -> str:
    if not mapping:
        return ""
    pairs = ", ".join(f"{ours} = {theirs}" for ours, theirs in
                      mapping.items())
    note = f"Paper's letters: {pairs}."
    if _paper(scenario)[0] == "Fig. 9":
        note += ("\nThe paper's a is a right turn inside\navoidance, not a "
                 "mode switch: its b–f\nare our S1 a–e.")
    return note


def plot_trajectories(scenario, results, *, min_phase: float = MIN_PHASE,
                      title: str = None, fig=None, robot: str = "kinematic"):
    """A figure of ``scenario`` with the runs in ``results`` (one per start,
    any subset, in start order); its title names the planner when not
    ``paper`` and ``robot`` (the robot kind the runs had) when not
    ``kinematic``. Returns the figure."""
    results = sorted(results, key=lambda r: r.start_index)
    fig = fig or plt.figure(figsize=(11.5, 7.4))
    grid = fig.add_gridspec(1, 2, width_ratios=[3.0, 1.45], wspace=0.03,
                            left=0.06, right=0.995, top=0.94, bottom=0.07)
    ax = fig.add_subplot(grid[0])
    side = fig.add_subplot(grid[1])
    side.axis("off")
    field = ObstacleField(scenario.obstacles)
    phases, points = switch_points(results, min_duration=min_phase)
    mapping = paper_letters(scenario, points)

    bounds = _workspace(scenario, results)
    draw_obstacles(ax, scenario.obstacles)
    for n, result in enumerate(results):
        style = start_style(result.start_index)
        draw_path(ax, result.poses, result.modes, zorder=4 + 0.01 * n,
                  **style)
        draw_direction(ax, result.poses, result.modes)
    # The robot where each run starts and where each lettered switch is.
    snapshots = [(r, 0) for r in results]
    by_start = {r.start_index: r for r in results}
    snapshots += [(by_start[p.start_index], p.sample) for p in points]
    drawn, rays = [], []
    for result, k in snapshots:
        # Switches close together (a corner wrapped in several phases)
        # would stack outlines into a blot: one robot per spot.
        here = result.poses[k, :2]
        if any(np.hypot(*(here - other)) < 0.3 for other in drawn):
            continue
        drawn.append(here)
        draw_robot(ax, result.poses[k], result.ranges[k],
                   robot=scenario.robot, sonar=scenario.sonar, alpha=0.9)
        echo = np.asarray(result.ranges[k]) < scenario.sonar.max_range - 1e-9
        rays += [(a, b) for a, b, e in zip(
            mount_points(result.poses[k], scenario.sonar),
            echo_points(result.poses[k], result.ranges[k], scenario.sonar),
            echo) if e]
    u0, v0, u1, v1 = bounds
    ax.set_xlim(u0, u1)
    ax.set_ylim(v0, v1)
    ax.set_aspect("equal")
    # Labels go last, sized as drawn, clear of everything else.
    placer = _LabelPlacer(
        ax, field, [r.poses[:, :2] for r in results],
        [(d, scenario.robot.body_radius) for d in drawn],
        [r.start[:2] for r in results] + [scenario.goal], bounds, rays)
    for result in results:
        u, v = result.start[:2]
        ax.plot(u, v, marker="s", markersize=7, color="black", zorder=8)
        text = ax.annotate(start_label(result.start_index), (u, v),
                           xytext=(u, v), ha="center", va="center",
                           fontsize=10, fontweight="bold", zorder=9)
        text.xyann = tuple(placer.place((u, v), placer.size(text),
                                        leader=False))
    ax.plot(*scenario.goal, marker="*", markersize=17, color="#ffd60a",
            markeredgecolor="black", zorder=8)
    for p in points:
        where = by_start[p.start_index].poses[p.sample, :2]
        text = ax.annotate(
            p.label, where, xytext=where, ha="center", va="center",
            fontsize=9.5, fontweight="bold", zorder=10,
            bbox=dict(boxstyle="round,pad=0.22", facecolor="white",
                      edgecolor="black", linewidth=0.8),
            arrowprops=dict(arrowstyle="-", linewidth=0.8, shrinkA=0,
                            shrinkB=2))
        text.xyann = tuple(placer.place(where, placer.size(text)))
    ax.set_xlabel("u (m)")
    ax.set_ylabel("v (m)")
    ax.grid(True, color="#e0e0e0", linewidth=0.6, zorder=0)
    ax.set_axisbelow(True)
    ax.set_title(title or _title(scenario) + made_by_text(scenario, robot),
                 fontsize=12, loc="left")

    handles = [
        Line2D([], [], color=MODE_COLORS[TRACKING], lw=2.5,
               label=MODE_LABELS[TRACKING]),
        Line2D([], [], color=MODE_COLORS[AVOIDANCE], lw=2.5,
               label=MODE_LABELS[AVOIDANCE]),
        Line2D([], [], color=MODE_COLORS[SELF_ROTATION], lw=2.5,
               marker="o", markersize=4,
               label="self-rotation (dots: in place)"),
    ]
    # The legend names only the starts drawn: a figure of S2 alone is
    # dashed (S2's style everywhere), and says so.
    if len(results) > 1 or (results and start_style(
            results[0].start_index)["linestyle"] != "solid"):
        handles += [Line2D([], [], color="#555555",
                           **start_style(r.start_index),
                           label=f"path from {start_label(r.start_index)}")
                    for r in results]
    drawn_starts = [start_label(r.start_index) for r in results]
    starts_text = ", ".join(drawn_starts[:3]) + (
        ", …" if len(drawn_starts) > 3 else "")
    handles += [
        patches.Patch(facecolor=OBSTACLE_FACE, edgecolor=OBSTACLE_EDGE,
                      label="obstacle"),
        Line2D([], [], color="black", marker="s", lw=0, markersize=7,
               label=f"start {starts_text}"),
        Line2D([], [], color="#ffd60a", markeredgecolor="black", marker="*",
               lw=0, markersize=14, label=f"object {point(scenario.goal)}"),
        Line2D([], [], color="black", marker="o", markerfacecolor="white",
               lw=0, markersize=11,
               label=f"robot ({number(scenario.robot.body_radius)} m) at "
               f"start, switch"),
        Line2D([], [], color=ECHO_COLOR, lw=1.0, label="sonar echo (range)"),
        Line2D([], [], color=NO_ECHO_COLOR, lw=0.8, linestyle=(0, (2, 2)),
               label=f"sonar, no echo (d_e = "
               f"{number(scenario.sonar.max_range)} m)"),
    ]
    if points:
        # The example is a switch on the figure, of a start drawn.
        first = points[0]
        handles.append(patches.Patch(
            facecolor="white", edgecolor="black",
            label=f"{first.label}: switch of "
            f"{start_label(first.start_index)}'s run (phases ≥ "
            f"{number(min_phase)} s)"))
    legend = side.legend(handles=handles, loc="upper left", fontsize=8.5,
                         frameon=False, borderaxespad=0.0, handlelength=2.6)
    fig.canvas.draw()  # the legend's height decides where the text goes
    box = legend.get_window_extent().transformed(side.transAxes.inverted())
    sequence = _sequence_text(scenario, results, phases, points, mapping)
    side.text(0.0, box.y0 - 0.03, sequence, transform=side.transAxes,
              va="top", ha="left", family="monospace", fontsize=7.5)
    note = _mapping_note(scenario, mapping)
    footer = (f"Path coloured by mode at every planner tick.\nLabels mark "
              f"switches between phases of at least {number(min_phase)} s;"
              f"\nshorter blips (corner wrapping) are coloured\nbut not "
              f"labelled.")
    side.text(0.0, 0.0, (note + "\n\n" if note else "") + footer,
              transform=side.transAxes, va="bottom", ha="left",
              fontsize=7.5, color="#444444")
    return fig


def _title(scenario) -> str:
    paper = _paper(scenario)
    goal = f"object {point(scenario.goal)}"
    if paper:
        return (f"{paper[0]}: {paper[1]} (layout rebuilt from the text), "
                f"{goal}")
    return f"{scenario.name}: {goal}"


def clearances(scenario, poses) -> np.ndarray:
    """Distance (m) from the body disk to the nearest obstacle at each pose
    (negative: overlapping); +inf in a world without obstacles. Its minimum
    over a run is ``SimulationResult.min_clearance``."""
    field = ObstacleField(scenario.obstacles)
    if field.empty:
        return np.full(len(poses), np.inf)
    return (field.signed_distances(np.asarray(poses)[:, :2])
            - scenario.robot.body_radius)


def plot_time_series(scenario, result, *, min_phase: float = MIN_PHASE,
                     fig=None, robot: str = "kinematic"):
    """One run against time: d_ro, clearance, mode, wheel speeds and the
    sonar intensities d_mi = d_e - d_si; the title names what made the run
    as :func:`plot_trajectories`'s. Returns the figure."""
    fig = fig or plt.figure(figsize=(10.5, 10.5))
    axes = fig.subplots(5, 1, sharex=True, gridspec_kw=dict(
        height_ratios=[0.9, 0.8, 0.8, 0.9, 1.1], hspace=0.14))
    fig.subplots_adjust(left=0.1, right=0.88, top=0.92, bottom=0.075)
    t = result.times
    goal = np.asarray(scenario.goal)
    d_ro = np.hypot(result.poses[:, 0] - goal[0],
                    result.poses[:, 1] - goal[1])
    _, points = run_switches(result, min_duration=min_phase)
    fig.suptitle(f"{scenario.name}{made_by_text(scenario, robot)}, start "
                 f"{start_label(result.start_index)} "
                 f"{point(result.start[:2])}: {result.outcome} at "
                 f"t = {result.sim_time:.1f} s", fontsize=12)
    mapping = paper_letters(scenario, points)
    if mapping:
        fig.text(0.5, 0.955, "Paper's letters: " + ", ".join(
            f"{ours} = {theirs}" for ours, theirs in mapping.items()),
            ha="center", fontsize=8.5, color="#444444")

    ax = axes[0]
    ax.plot(t, d_ro, color="black", linewidth=1.2)
    ax.set_ylabel("d_ro (m)")
    ax.set_ylim(bottom=0.0)

    ax = axes[1]
    clearance = clearances(scenario, result.poses)
    d_s = scenario.planner.d_s
    if np.isfinite(clearance).any():
        ax.plot(t, clearance, color="#444444", linewidth=1.0)
        k = int(np.argmin(clearance))
        # Unclipped: a minimum at the first or last sample sits on the
        # axis's edge, where a clipped dot showed half.
        ax.plot(t[k], clearance[k], marker="o", color="#c1121f",
                markersize=5, zorder=5, clip_on=False)
        # The note goes under the minimum, where no part of the curve can
        # be; towards the middle of the axis, so that it stays inside.
        right = t[k] > 0.5 * (t[0] + t[-1])
        ax.annotate(f"min_clearance {number(clearance[k], 3)} m",
                    (t[k], clearance[k]), xytext=(-6 if right else 6, -5),
                    textcoords="offset points", fontsize=8,
                    ha="right" if right else "left", va="top",
                    color="#c1121f", bbox=dict(facecolor="white",
                                               edgecolor="none", alpha=0.8,
                                               pad=1.0))
        ax.axhline(d_s, color="#666666", linestyle="--", linewidth=0.8)
        ax.text(1.005, d_s, f"d_s = {number(d_s)}", fontsize=8,
                va="center", transform=ax.get_yaxis_transform())
        top = max(min(float(np.nanmax(clearance[np.isfinite(clearance)])),
                      1.0), d_s) + 0.1
        low = float(clearance[k])
        # Room under the minimum for its note: a fifth of the panel.
        bottom = min(min(0.0, low) - 0.02, (low - 0.2 * top) / 0.8)
        ax.set_ylim(bottom, top)
    else:
        ax.text(0.5, 0.5, "no obstacles", transform=ax.transAxes,
                ha="center", va="center", color="#666666")
    ax.set_ylabel("clearance (m)")
    # What clearance means, as a footnote of the figure: inside the panel
    # it sat on the curve wherever the robot was far from obstacles.
    fig.text(0.1, 0.008, "clearance: body disk to nearest obstacle (true "
             "geometry); not bounded by d_s, which the planner keeps along "
             "its sonar beams", fontsize=7.5, color="#444444", va="bottom",
             ha="left")

    ax = axes[2]
    rows = [Mode.MOTION_TRACKING, Mode.OBSTACLE_AVOIDANCE,
            Mode.SELF_ROTATION_CW, Mode.SELF_ROTATION_CCW]
    period = float(np.median(np.diff(t))) if len(t) > 1 else 0.1
    for row, mode in enumerate(rows):
        spans = [(t[first] - period, (stop - first) * period)
                 for kind, first, stop in runs_of(
                     [int(m) == int(mode) for m in result.modes]) if kind]
        ax.broken_barh(spans, (row - 0.35, 0.7),
                       facecolors=MODE_COLORS[phase_kind(mode)])
    ax.set_yticks(range(len(rows)), ["tracking", "avoidance",
                                     "self-rot. CW", "self-rot. CCW"])
    ax.set_ylim(len(rows) - 0.5, -0.5)
    ax.set_ylabel("mode")

    ax = axes[3]
    v_max = scenario.robot.v_max
    ax.plot(t, result.wheel_velocities[:, 0], color="#c1121f",
            linewidth=0.9, label="v_r")
    ax.plot(t, result.wheel_velocities[:, 1], color="#1d3557",
            linewidth=0.9, label="v_l")
    for bound in (v_max, -v_max):
        ax.axhline(bound, color="#666666", linestyle="--", linewidth=0.8)
    ax.text(1.005, v_max, "+v_max", transform=ax.get_yaxis_transform(),
            fontsize=8, va="center")
    ax.text(1.005, -v_max, "−v_max", transform=ax.get_yaxis_transform(),
            fontsize=8, va="center")
    ax.set_ylim(-1.2 * v_max, 1.2 * v_max)
    ax.set_ylabel("wheel speed (m/s)")
    ax.legend(loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize=8,
              frameon=False, handlelength=1.2)

    ax = axes[4]
    intensity = scenario.sonar.max_range - np.asarray(result.ranges)
    image = ax.imshow(
        intensity.T, aspect="auto", interpolation="nearest", cmap="magma_r",
        vmin=0.0, vmax=scenario.sonar.max_range,
        extent=(t[0] - period, t[-1], intensity.shape[1] + 0.5, 0.5))
    ax.set_yticks(range(1, intensity.shape[1] + 1),
                  [f"s{i}" for i in range(1, intensity.shape[1] + 1)])
    ax.set_ylabel("sonar")
    ax.set_xlabel("t (s)")
    # The colour bar gets its own axes so that the time axes stay aligned.
    box = ax.get_position()
    bar = fig.colorbar(image, cax=fig.add_axes(
        (box.x1 + 0.012, box.y0, 0.015, box.height)))
    bar.set_label("d_mi = d_e − d_si (m)", fontsize=8)
    for ax in axes:
        ax.grid(True, axis="x", color="#e0e0e0", linewidth=0.6)
        ax.set_axisbelow(True)
        for p in points:
            ax.axvline(p.time, color="black", linestyle=":", linewidth=0.9)
    span = max(float(t[-1] - t[0]), 1e-9)
    times = [p.time for p in points]
    for n, p in enumerate(points):
        # Labels closer than 6 % of the axis would overlap. Set apart
        # sideways, the earlier to the left of its line and the later to
        # the right: stacked upwards, the upper one ran into the
        # subtitle (the paper's letters). Only a label with close
        # neighbours on both sides goes up a line.
        before = n > 0 and p.time - times[n - 1] < 0.06 * span
        after = n + 1 < len(times) and times[n + 1] - p.time < 0.06 * span
        ha, dx, dy = (("center", 0, 14) if before and after else
                      ("right", -2, 3) if after else
                      ("left", 2, 3) if before else ("center", 0, 3))
        axes[0].annotate(p.label, (p.time, 1.0),
                         xycoords=("data", "axes fraction"),
                         xytext=(dx, dy), textcoords="offset points",
                         ha=ha, va="bottom", fontweight="bold",
                         fontsize=9)
    axes[-1].set_xlim(t[0] - period, t[-1])
    return fig


def write_scenario_figures(jobs, results, out_dir, *, formats=("png",),
                           min_phase: float = MIN_PHASE, progress=True,
                           force: bool = False, plan=None,
                           robot: str = "kinematic") -> list[str]:
    """For each scenario in ``jobs`` (a list of (scenario, start_index)
    matching ``results``): a figure with all its runs and a time series per
    run, under the safe, unique names of
    :func:`drake_adaptive.viz.outputs.plan_figure_files` (``plan``, or
    planned here); ``robot``: the robot kind the runs had. Without ``force`` no existing file is replaced
    (``FileExistsError``). Returns the paths written."""
    from drake_adaptive.viz.outputs import (
        plan_figure_files, save_figure)
    plan = plan or plan_figure_files(jobs, out_dir, formats=formats,
                                     robot=robot)
    os.makedirs(out_dir, exist_ok=True)
    by_job = dict(zip(((id(s), k) for s, k in jobs), results))
    written = []
    for entry in plan:
        began = time.perf_counter()
        runs = [by_job[(id(entry.scenario), k)] for k in entry.starts]
        figures = [(entry.figure, plot_trajectories(
            entry.scenario, runs, min_phase=min_phase, robot=robot))]
        for r in runs:
            figures.append((entry.series[r.start_index], plot_time_series(
                entry.scenario, r, min_phase=min_phase, robot=robot)))
        for paths, fig in figures:
            for path in paths:
                save_figure(fig, path, force=force)
                written.append(path)
            plt.close(fig)
        if progress:
            print(f"wrote {entry.figure[0]} and {len(runs)} time series "
                  f"({time.perf_counter() - began:.1f} s)", file=sys.stderr,
                  flush=True)
    return written
