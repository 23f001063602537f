"""A run replayed in Drake's Meshcat, live or as one self-contained HTML file.

The scene is drawn with Meshcat's own primitives, not a MeshcatVisualizer:
the closed loop is planar and has no SceneGraph, and a replay of a logged
:class:`~drake_adaptive.runs.simulate.SimulationResult` needs no simulation. The
animation is recorded into a ``MeshcatAnimation`` whose tracks are only
transforms and ``visible`` flags, the two kinds Meshcat documents for
animations. So what would need a property that changes continuously is
built from pieces switched on and off:

- each sonar beam is a set of line pieces, one per range bin, coloured by
  range; the one for the present reading is shown;
- the path so far is a chain of short pieces in the mode's colour, each
  shown from the moment the robot has driven it.

``Meshcat.StaticHtml()`` then packs scene and animation into one HTML file
that a browser plays with no server.
"""

import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np
from pydrake.geometry import (
    Box as BoxShape, Cylinder, Meshcat, MeshcatAnimation, Rgba, Sphere)
from pydrake.math import RigidTransform, RotationMatrix

from drake_adaptive.worlds.geometry import (
    Circle, Polygon, as_polygon_or_circle, triangulate)
from drake_adaptive.viz.plotting import MODE_COLORS, SELF_ROTATION, phase_kind

ROOT = "/drake_adaptive"
OBSTACLE_HEIGHT = 0.3
RANGE_BINS = 8
"""Range bins per sonar beam, evenly over (0, d_e); a reading of exactly
d_e (no echo) has its own faint piece."""


def _rgba(hex_color: str, alpha: float = 1.0) -> Rgba:
    value = int(hex_color.lstrip("#"), 16)
    return Rgba(((value >> 16) & 255) / 255.0, ((value >> 8) & 255) / 255.0,
                (value & 255) / 255.0, alpha)


def _range_rgba(fraction: float) -> Rgba:
    """Near echoes red, far ones yellow (fraction of d_e)."""
    return Rgba(0.85, 0.1 + 0.8 * fraction, 0.1, 1.0)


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
    """The body, its heading mark and every sonar piece, in the body frame
    at ``{prefix}/robot``."""
    robot, sonar = scenario.robot, scenario.sonar
    path = f"{prefix}/robot"
    meshcat.SetObject(f"{path}/body", Cylinder(robot.body_radius, 0.12),
                      Rgba(0.25, 0.45, 0.85, 0.9))
    meshcat.SetTransform(f"{path}/body", RigidTransform([0.0, 0.0, 0.06]))
    meshcat.SetObject(f"{path}/heading",
                      BoxShape(robot.body_radius, 0.05, 0.03),
                      Rgba(0.05, 0.05, 0.05, 1.0))
    meshcat.SetTransform(f"{path}/heading", RigidTransform(
        [robot.body_radius / 2.0, 0.0, 0.135]))
    step = sonar.max_range / RANGE_BINS
    for i, angle_deg in enumerate(sonar.angles_deg):
        # Paper angles are clockwise-positive (sonar.py).
        beam = -math.radians(angle_deg)
        c, s = math.cos(beam), math.sin(beam)
        for b in range(RANGE_BINS + 1):
            length = sonar.max_range if b == RANGE_BINS else (b + 0.5) * step
            start = sonar.mount_radius
            ends = np.array([[start * c, start * s],
                             [(start + length) * c, (start + length) * s]])
            no_echo = b == RANGE_BINS
            rgba = (Rgba(0.55, 0.55, 0.55, 0.45) if no_echo
                    else _range_rgba(b / RANGE_BINS))
            vertices, faces = _ribbon(ends, 0.008 if no_echo else 0.018,
                                      0.1)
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
    frames = int(math.ceil(duration / speed * frames_per_second)) + 1
    robot = f"{prefix}/robot"
    shown_bins = [None] * ranges.shape[1]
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
        print(f"replay of {scenario.name} start S{result.start_index + 1}: "
              f"{frames} frames ({duration:.0f} s at {speed:g}x) "
              f"({time.perf_counter() - began:.1f} s)", file=sys.stderr,
              flush=True)
    return animation


def write_html(scenario, result, path: str, *, meshcat: Meshcat = None,
               speed: float = 10.0, progress: bool = False) -> str:
    """Writes the replay of ``result`` as one self-contained HTML file."""
    meshcat = meshcat or Meshcat()
    replay(meshcat, scenario, result, speed=speed, progress=progress)
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    with open(path, "w", encoding="utf-8") as f:
        f.write(meshcat.StaticHtml())
    return path


# ------------------------------------------------- checking in a browser

CHROMIUM_FLAGS = (
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
    "--no-first-run", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--hide-scrollbars",
    "--window-size=1000,800")
"""Flags for a headless Chromium that needs no network and no GPU."""

# Injected into a copy of the page: reports script errors, and what was
# built, as console messages (which Chromium's --enable-logging prints).
_PROBE = """<script>
window.addEventListener('error', e => console.log(
  'DA-ERROR error: ' + e.message));
window.addEventListener('unhandledrejection', e => console.log(
  'DA-ERROR unhandled rejection: ' + e.reason));
(function () {
  const error = console.error;
  console.error = function (...args) {
    console.log('DA-ERROR console.error: ' + args.join(' '));
    error.apply(console, args);
  };
})();
window.addEventListener('load', () => setTimeout(() => console.log(
  'DA-CHECK ' + JSON.stringify({
    canvases: document.querySelectorAll('canvas').length})), 1000));
</script>"""


def find_chromium() -> str:
    """Path of a Chromium (Debian's ``chromium``) or Chrome, or None."""
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    return None


def _run_chromium(chromium, url, extra, timeout):
    with tempfile.TemporaryDirectory(prefix="da-chromium-") as profile:
        return subprocess.run(
            [chromium, *CHROMIUM_FLAGS, f"--user-data-dir={profile}",
             *extra, url], capture_output=True, text=True, timeout=timeout)


def _count_pixels(png_path) -> dict:
    import matplotlib.image
    rgb = matplotlib.image.imread(png_path)[..., :3]
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return {
        # The robot's body (and tracking path): clearly blue.
        "blue": int(((b > r + 0.3) & (b > g + 0.15)).sum()),
        # Avoidance path and near echoes: orange-red.
        "red": int(((r > 0.6) & (g < 0.45) & (b < 0.25)).sum()),
        # The object: yellow.
        "yellow": int(((r > 0.7) & (g > 0.6) & (b < 0.3)).sum()),
        "dark": int((rgb.max(axis=-1) < 0.5).sum()),
    }


def check_in_chromium(html_path: str, *, chromium: str = None,
                      virtual_time_ms: int = 8000, timeout: float = 180.0,
                      screenshot: str = None) -> dict:
    """Opens (a copy of) ``html_path`` in headless Chromium, with a probe
    that reports script errors, and takes a screenshot after
    ``virtual_time_ms`` of page time (the replay plays on load). Returns
    ``{"errors": [...], "canvases": n, "pixels": {...}, "screenshot":
    path, "ok": bool}``; ``ok`` means no script error, a WebGL canvas, and
    the robot, the avoidance path and the object all on the screenshot."""
    chromium = chromium or find_chromium()
    if chromium is None:
        raise FileNotFoundError(
            "no Chromium found; install it (Debian: `apt-get install "
            "chromium`)")
    html_path = os.path.abspath(html_path)
    screenshot = os.path.abspath(
        screenshot or os.path.splitext(html_path)[0] + ".png")
    if os.path.exists(screenshot):
        os.remove(screenshot)
    with open(html_path, encoding="utf-8") as f:
        html = f.read()
    with tempfile.TemporaryDirectory(prefix="da-check-") as scratch:
        probed = os.path.join(scratch, "probed.html")
        with open(probed, "w", encoding="utf-8") as f:
            f.write(html.replace("<head>", "<head>\n" + _PROBE, 1))
        run = _run_chromium(chromium, "file://" + probed, [
            "--enable-logging=stderr", "--v=0",
            f"--screenshot={screenshot}",
            f"--virtual-time-budget={int(virtual_time_ms)}"], timeout)
    errors = re.findall(r'"DA-ERROR (.*?)", source:', run.stderr)
    checks = re.findall(r'"DA-CHECK (.*?)", source:', run.stderr)
    report = {"errors": errors, "canvases": 0}
    if checks:
        report.update(json.loads(checks[-1].replace('\\"', '"')))
    else:
        report["errors"].append("the page did not finish loading")
    report["screenshot"] = screenshot if os.path.exists(screenshot) else None
    report["pixels"] = (_count_pixels(screenshot) if report["screenshot"]
                        else {})
    pixels = report["pixels"]
    report["ok"] = bool(
        not report["errors"] and report["canvases"] >= 1 and pixels
        and pixels["blue"] > 100 and pixels["red"] > 30
        and pixels["yellow"] > 10)
    return report
