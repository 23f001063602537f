"""A run replayed in Drake's Meshcat, live or as one self-contained HTML file.

The scene is drawn with Meshcat's own primitives, not a MeshcatVisualizer:
the closed loop is planar and has no SceneGraph, and a replay of a logged
:class:`~drake_adaptive.loop.simulate.SimulationResult` needs no simulation. The
animation is recorded into a ``MeshcatAnimation`` whose tracks are only
transforms and ``visible`` flags, the two kinds Meshcat documents for
animations. So what would need a property that changes continuously is
built from pieces switched on and off:

- each sonar beam is a set of line pieces, one per range bin, coloured by
  range; the one for the present reading is shown;
- the path so far is a chain of short pieces in the mode's colour, each
  shown from the moment the robot has driven it.

- the robot's top disk shows the present mode: one disk per mode colour,
  the present one shown.

``Meshcat.StaticHtml()`` then packs scene and animation into one HTML file
that a browser plays with no server; :func:`write_html` adds a legend and
a readout of the simulated time and mode to that page.

Meshcat's default lights shade the flat path strips darker than their
colour; :func:`replay` sets an even light (:func:`flat_lighting`) so that the
modes show the colours of the figures' legend. The beams are placed by
:mod:`drake_adaptive.systems.beams`, the one home of the paper-to-world
beam convention.
"""

import html
import json
import logging
import math
import os
import sys
import time

import numpy as np
from pydrake.geometry import (
    Box as BoxShape, Cylinder, Meshcat, MeshcatAnimation, Rgba, Sphere)
from pydrake.math import RigidTransform, RotationMatrix

from drake_adaptive.systems.beams import echo_points, mount_points
from drake_adaptive.viz.phases import phase_kind, runs_of, start_label
from drake_adaptive.viz.style import (
    ECHO_COLOR, MODE_COLORS, MODE_LABELS, NO_ECHO_COLOR, PHASE_KINDS,
    SELF_ROTATION, number, point)
from drake_adaptive.geometry.obstacles import (
    OBSTACLE_HEIGHT, Circle, Polygon, as_polygon_or_circle, triangulate)

ROOT = "/drake_adaptive"
RANGE_BINS = 8
"""Range bins per sonar beam, evenly over (0, d_e); a reading of exactly
d_e (no echo) has its own faint piece."""


def _rgba(hex_color: str, alpha: float = 1.0) -> Rgba:
    value = int(hex_color.lstrip("#"), 16)
    return Rgba(((value >> 16) & 255) / 255.0, ((value >> 8) & 255) / 255.0,
                (value & 255) / 255.0, alpha)


def _range_rgba(fraction: float) -> Rgba:
    """Echo colour for a reading at ``fraction`` of d_e: the figures'
    purple, dark near and pale far (never a mode's colour)."""
    base = _rgba(ECHO_COLOR)
    mix = 0.55 * fraction
    return Rgba(base.r() + (1.0 - base.r()) * mix,
                base.g() + (1.0 - base.g()) * mix,
                base.b() + (1.0 - base.b()) * mix, 1.0)


def _prism(vertices, height):
    """Vertices (3, 2N) and faces (3, M) of ``vertices`` extruded to
    ``height``."""
    points = np.asarray(vertices, dtype=float)
    n = len(points)
    bottom = np.column_stack([points, np.zeros(n)])
    top = np.column_stack([points, np.full(n, height)])
    faces = []
    for i, j, k in triangulate(points):
        faces.append((n + i, n + j, n + k))
        faces.append((k, j, i))
    for i in range(n):
        j = (i + 1) % n
        faces += [(i, j, n + j), (i, n + j, n + i)]
    return (np.vstack([bottom, top]).T.copy(order="F"),
            np.asarray(faces, dtype=np.int32).T.copy(order="F"))


def _ribbon(points, width: float, z: float):
    """A flat strip ``width`` wide along the polyline ``points`` (N, 2), as
    triangle-mesh (vertices, faces). Browsers draw WebGL lines one pixel
    wide whatever width is asked for; a strip keeps paths and rays
    readable."""
    points = np.asarray(points, dtype=float)
    tangents = np.gradient(points, axis=0) if len(points) > 2 else (
        np.repeat(points[-1:] - points[:1], len(points), axis=0))
    norms = np.hypot(tangents[:, 0], tangents[:, 1])
    norms[norms < 1e-12] = 1.0
    normals = np.column_stack([-tangents[:, 1], tangents[:, 0]]) / (
        norms[:, None]) * (width / 2.0)
    left, right = points + normals, points - normals
    n = len(points)
    vertices = np.empty((2 * n, 3))
    vertices[0::2, :2], vertices[1::2, :2] = left, right
    vertices[:, 2] = z
    faces = []
    for k in range(n - 1):
        a, b, c, d = 2 * k, 2 * k + 1, 2 * k + 2, 2 * k + 3
        faces += [(a, b, d), (a, d, c)]
    return (vertices.T.copy(order="F"),
            np.asarray(faces, dtype=np.int32).reshape(-1, 3).T.copy(
                order="F"))


def draw_world(meshcat: Meshcat, scenario, *, prefix: str = ROOT):
    """Floor, obstacles (extruded), object and starts under ``prefix``."""
    grey = Rgba(0.55, 0.58, 0.62, 1.0)
    if len(scenario.workspace) == 4:
        u0, v0, u1, v1 = scenario.workspace
        meshcat.SetObject(f"{prefix}/floor", BoxShape(u1 - u0, v1 - v0, 0.01),
                          Rgba(0.96, 0.96, 0.94, 1.0))
        meshcat.SetTransform(f"{prefix}/floor", RigidTransform(
            [(u0 + u1) / 2.0, (v0 + v1) / 2.0, -0.006]))
    for k, obstacle in enumerate(scenario.obstacles):
        path = f"{prefix}/obstacles/{k}"
        shape = as_polygon_or_circle(obstacle)
        if isinstance(shape, Circle):
            meshcat.SetObject(path, Cylinder(shape.radius, OBSTACLE_HEIGHT),
                              grey)
            meshcat.SetTransform(path, RigidTransform(
                [shape.center[0], shape.center[1], OBSTACLE_HEIGHT / 2.0]))
        elif isinstance(shape, Polygon):
            vertices, faces = _prism(shape.vertices, OBSTACLE_HEIGHT)
            meshcat.SetTriangleMesh(path, vertices, faces, grey)
    meshcat.SetObject(f"{prefix}/object", Sphere(0.08),
                      Rgba(1.0, 0.84, 0.04, 1.0))
    meshcat.SetTransform(f"{prefix}/object", RigidTransform(
        [scenario.goal[0], scenario.goal[1], 0.08]))
    for k, start in enumerate(scenario.starts):
        path = f"{prefix}/starts/{k}"
        meshcat.SetObject(path, BoxShape(0.1, 0.1, 0.02),
                          Rgba(0.0, 0.0, 0.0, 1.0))
        meshcat.SetTransform(path, RigidTransform([start[0], start[1], 0.01]))


def _bin_of(reading: float, max_range: float) -> int:
    """Index of the piece that shows ``reading``: RANGE_BINS for no echo."""
    if reading >= max_range - 1e-9:
        return RANGE_BINS
    return min(int(reading / max_range * RANGE_BINS), RANGE_BINS - 1)


def draw_robot(meshcat: Meshcat, scenario, *, prefix: str = ROOT):
    """The body, its heading mark, a top disk per mode colour and every
    sonar piece, in the body frame at ``{prefix}/robot``."""
    robot, sonar = scenario.robot, scenario.sonar
    path = f"{prefix}/robot"
    meshcat.SetObject(f"{path}/body", Cylinder(robot.body_radius, 0.12),
                      Rgba(0.35, 0.36, 0.38, 0.9))
    meshcat.SetTransform(f"{path}/body", RigidTransform([0.0, 0.0, 0.06]))
    for kind in PHASE_KINDS:
        meshcat.SetObject(f"{path}/mode/{kind}",
                          Cylinder(0.8 * robot.body_radius, 0.01),
                          _rgba(MODE_COLORS[kind]))
        meshcat.SetTransform(f"{path}/mode/{kind}",
                             RigidTransform([0.0, 0.0, 0.125]))
    meshcat.SetObject(f"{path}/heading",
                      BoxShape(robot.body_radius, 0.05, 0.03),
                      Rgba(0.05, 0.05, 0.05, 1.0))
    meshcat.SetTransform(f"{path}/heading", RigidTransform(
        [robot.body_radius / 2.0, 0.0, 0.14]))
    step = sonar.max_range / RANGE_BINS
    # In the body frame: the pose (0, 0, 0).
    starts = mount_points([0.0, 0.0, 0.0], sonar)
    for b in range(RANGE_BINS + 1):
        no_echo = b == RANGE_BINS
        length = sonar.max_range if no_echo else (b + 0.5) * step
        ends = echo_points([0.0, 0.0, 0.0], [length] * len(starts), sonar)
        rgba = (_rgba(NO_ECHO_COLOR, 0.45) if no_echo
                else _range_rgba(b / RANGE_BINS))
        for i, (a, e) in enumerate(zip(starts, ends)):
            vertices, faces = _ribbon(np.array([a, e]),
                                      0.008 if no_echo else 0.018, 0.1)
            meshcat.SetTriangleMesh(f"{path}/sonar/s{i + 1}/{b}", vertices,
                                    faces, rgba)


def _path_pieces(result, piece_ticks: int):
    """(first, last, kind) sample ranges of the path, split where the mode's
    kind changes and every ``piece_ticks`` samples."""
    kinds = [phase_kind(m) for m in result.modes]
    pieces, first = [], 0
    for k in range(1, len(kinds)):
        if kinds[k] != kinds[first] or k - first >= piece_ticks:
            pieces.append((first, k, kinds[k - 1] if k > first else
                           kinds[k]))
            first = k
    pieces.append((first, len(kinds) - 1, kinds[first]))
    return pieces


def draw_path(meshcat: Meshcat, result, *, prefix: str = ROOT,
              piece_ticks: int = 20) -> list[tuple[str, float]]:
    """The path as pieces; returns (path, time it is complete) of each."""
    shown = []
    poses = result.poses
    for n, (first, last, kind) in enumerate(_path_pieces(result,
                                                          piece_ticks)):
        path = f"{prefix}/path/{n}"
        # A piece ends where the next begins, so that the chain is unbroken.
        stop = min(last + 1, len(poses))
        rgba = _rgba(MODE_COLORS[kind])
        if kind == SELF_ROTATION:
            meshcat.SetObject(path, Sphere(0.03), rgba)
            meshcat.SetTransform(path, RigidTransform(
                [poses[first, 0], poses[first, 1], 0.02]))
        else:
            start = max(first - 1, 0)
            vertices, faces = _ribbon(poses[start:stop, :2], 0.035, 0.02)
            meshcat.SetTriangleMesh(path, vertices, faces, rgba)
        shown.append((path, float(result.times[stop - 1])))
    return shown


MAX_FRAMES = 100_000
"""Most frames in one replay (each is a transform and a few properties in
the HTML): 1500 s at the default 10x and 30 frames/s is 4,500. Without it
``--speed 1e-300`` never ended."""


def frame_count(duration: float, speed: float,
                frames_per_second: float = 30.0) -> float:
    """Frames of a replay of ``duration`` simulated seconds at ``speed``."""
    frames = duration / speed * frames_per_second
    return math.ceil(frames) + 1 if math.isfinite(frames) else math.inf


def _pose_transform(pose) -> RigidTransform:
    return RigidTransform(RotationMatrix.MakeZRotation(float(pose[2])),
                          [float(pose[0]), float(pose[1]), 0.0])


def replay(meshcat: Meshcat, scenario, result, *, speed: float = 10.0,
           frames_per_second: float = 30.0, prefix: str = ROOT,
           progress: bool = False) -> MeshcatAnimation:
    """Draws ``scenario`` and the run ``result`` in ``meshcat`` and sets an
    animation that replays the run at ``speed`` times real time. Works on a
    live Meshcat (a notebook's) as well as before ``StaticHtml()``."""
    began = time.perf_counter()
    meshcat.Delete(prefix)
    flat_lighting(meshcat)
    meshcat.SetProperty("/Axes", "visible", False)
    meshcat.SetProperty("/Grid", "visible", False)
    # A white sky: the grey obstacles stand out, as in the figures.
    meshcat.SetProperty("/Background", "top_color", [1.0, 1.0, 1.0])
    meshcat.SetProperty("/Background", "bottom_color", [0.93, 0.94, 0.96])
    draw_world(meshcat, scenario, prefix=prefix)
    draw_robot(meshcat, scenario, prefix=prefix)
    pieces = draw_path(meshcat, result, prefix=prefix)
    u, v = scenario.goal
    if len(scenario.workspace) == 4:
        u0, v0, u1, v1 = scenario.workspace
        u, v = (u0 + u1) / 2.0, (v0 + v1) / 2.0
    meshcat.SetCameraPose(np.array([u, v - 3.2, 4.6]),
                          np.array([u, v - 0.2, 0.0]))

    animation = MeshcatAnimation(frames_per_second=frames_per_second)
    animation.set_autoplay(True)
    animation.set_loop_mode(MeshcatAnimation.LoopMode.kLoopRepeat)
    times, poses, ranges = result.times, result.poses, result.ranges
    duration = float(times[-1])
    frames = frame_count(duration, speed, frames_per_second)
    if not frames <= MAX_FRAMES:
        raise ValueError(f"speed {speed:g}: {frames:.3g} frames, more than "
                         f"the {MAX_FRAMES:,} a replay may have")
    frames = int(frames)
    robot = f"{prefix}/robot"
    shown_bins = [None] * ranges.shape[1]
    kinds = [phase_kind(m) for m in result.modes]
    shown_kind = None
    pending = sorted(pieces, key=lambda p: p[1])
    for path, _ in pending:
        animation.SetProperty(0, path, "visible", False)
    next_piece = 0
    max_range = scenario.sonar.max_range
    for frame in range(frames):
        t = min(frame * speed / frames_per_second, duration)
        k = int(np.searchsorted(times, t, side="right")) - 1
        k = max(k, 0)
        animation.SetTransform(frame, robot, _pose_transform(poses[k]))
        if kinds[k] != shown_kind:
            for kind in PHASE_KINDS:
                animation.SetProperty(frame, f"{robot}/mode/{kind}",
                                      "visible", kind == kinds[k])
            shown_kind = kinds[k]
        for i, reading in enumerate(ranges[k]):
            b = _bin_of(float(reading), max_range)
            if b != shown_bins[i]:
                base = f"{robot}/sonar/s{i + 1}"
                if shown_bins[i] is None:
                    for other in range(RANGE_BINS + 1):
                        animation.SetProperty(frame, f"{base}/{other}",
                                              "visible", other == b)
                else:
                    animation.SetProperty(frame, f"{base}/{shown_bins[i]}",
                                          "visible", False)
                    animation.SetProperty(frame, f"{base}/{b}", "visible",
                                          True)
                shown_bins[i] = b
        while next_piece < len(pending) and pending[next_piece][1] <= t:
            animation.SetProperty(max(frame, 1), pending[next_piece][0],
                                  "visible", True)
            next_piece += 1
    meshcat.SetAnimation(animation)
    if progress:
        print(f"replay of {scenario.name} {start_label(result.start_index)}: "
              f"{frames} frames ({duration:.0f} s at {speed:g}x) "
              f"({time.perf_counter() - began:.1f} s)", file=sys.stderr,
              flush=True)
    return animation


def flat_lighting(meshcat: Meshcat, *, ambient: float = 3.0,
                  fill: float = 0.3):
    """Lights that keep colours as the legend shows them: an even ambient
    light and a soft fill for the obstacles' sides. Meshcat's default spot
    and point lights shade the flat path strips, seen from above, darker
    than their colour."""
    for light in ("SpotLight", "PointLightNegativeX", "PointLightPositiveX"):
        meshcat.SetProperty(f"/Lights/{light}/<object>", "intensity", 0.0)
    meshcat.SetProperty("/Lights/AmbientLight/<object>", "intensity",
                        ambient)
    meshcat.SetProperty("/Lights/FillLight/<object>", "intensity", fill)


def _swatch(color, *, shape="bar"):
    style = {"bar": "width:22px;height:5px",
             "dot": "width:10px;height:10px;border-radius:50%",
             "box": "width:11px;height:11px"}[shape]
    return (f'<span style="display:inline-block;{style};background:{color};'
            f'margin-right:6px;vertical-align:middle"></span>')


def overlay_html(scenario, result, *, speed: float) -> str:
    """The legend and the live time-and-mode readout added to the page:
    a box of HTML and a script that reads the Meshcat animation's clock
    (``viewer.animator``) and shows the simulated time and the mode that
    drives the robot at that time."""
    kinds = [phase_kind(m) for m in result.modes]
    changes = [[round(float(result.times[first]), 3), MODE_LABELS[kind],
                MODE_COLORS[kind]] for kind, first, _ in runs_of(kinds)]
    duration = float(result.times[-1])
    rows = "".join(f"<div>{_swatch(MODE_COLORS[k])}{MODE_LABELS[k]}</div>"
                   for k in PHASE_KINDS)
    title = html.escape(
        f"{scenario.name} {start_label(result.start_index)} "
        f"{point(result.start[:2])} → object {point(scenario.goal)}: "
        f"{result.outcome} at {result.sim_time:.1f} s")
    legend = (
        f'<div style="font-weight:bold;margin-bottom:4px">{title}</div>'
        f'<div style="margin-bottom:2px">path and robot top: mode</div>'
        f"{rows}"
        f"<div>{_swatch(ECHO_COLOR)}sonar echo (dark near, pale far)</div>"
        f"<div>{_swatch(NO_ECHO_COLOR)}sonar, no echo "
        f"(d_e = {number(scenario.sonar.max_range)} m)</div>"
        f'<div>{_swatch("#8c9399", shape="box")}obstacle</div>'
        f'<div>{_swatch("#ffd60a", shape="dot")}object</div>'
        f'<div>{_swatch("#000000", shape="box")}start</div>'
        f'<div style="color:#555">played at {number(speed)}× real time'
        f"</div>")
    box = ("position:fixed;left:10px;top:10px;z-index:10;"
           "background:rgba(255,255,255,0.92);border:1px solid #bbb;"
           "border-radius:4px;padding:8px 10px;font:13px sans-serif;"
           "color:#222;pointer-events:none")
    readout_style = (box.replace("top:10px", "bottom:10px")
                     + ";font:bold 16px sans-serif")
    return f"""
<div id="da-legend" style="{box}">{legend}</div>
<div id="da-readout" style="{readout_style}">t = 0.0 s</div>
<script>
(function () {{
  const changes = {json.dumps(changes)};
  const speed = {json.dumps(float(speed))}, duration = {json.dumps(duration)};
  const readout = document.getElementById("da-readout");
  function update() {{
    let clip = 0;
    if (typeof viewer !== "undefined" && viewer.animator) {{
      clip = viewer.animator.actions.reduce((m, a) => Math.max(m, a.time), 0);
    }}
    const t = Math.min(clip * speed, duration);
    let k = 0;
    while (k + 1 < changes.length && changes[k + 1][0] <= t + 1e-9) k++;
    readout.innerHTML = "t = " + t.toFixed(1) + " s of " +
      duration.toFixed(0) + " s &nbsp; mode: " +
      '<span style="color:' + changes[k][2] + '">' + changes[k][1] +
      "</span>";
    requestAnimationFrame(update);
  }}
  requestAnimationFrame(update);
}})();
</script>
"""


def quiet_meshcat() -> Meshcat:
    """A Meshcat server that does not log ``Meshcat listening for
    connections at http://...`` (Drake's INFO line): a replay goes to a
    file, and nobody is meant to connect to the server that builds it;
    ``simulate --meshcat`` says the URL once itself."""
    # pydrake hands Drake's log lines to Python's logger "drake".
    drake_log = logging.getLogger("drake")
    level = drake_log.level
    drake_log.setLevel(max(logging.WARNING, drake_log.getEffectiveLevel()))
    try:
        return Meshcat()
    finally:
        drake_log.setLevel(level)


def write_html(scenario, result, path: str, *, meshcat: Meshcat = None,
               speed: float = 10.0, progress: bool = False) -> str:
    """Writes the replay of ``result`` as one self-contained HTML file, with
    a legend and a readout of the simulated time and mode."""
    meshcat = meshcat or quiet_meshcat()
    replay(meshcat, scenario, result, speed=speed, progress=progress)
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    page = meshcat.StaticHtml()
    extra = overlay_html(scenario, result, speed=speed)
    at = page.rfind("</body>")
    page = page[:at] + extra + page[at:] if at >= 0 else page + extra
    from drake_adaptive.viz.outputs import open_output
    with open_output(path, text=True) as f:
        f.write(page)
    return path
