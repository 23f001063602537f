"""A headless-Chromium check of an HTML page, for the tests only.

Opens a copy of the page with a probe that reports script errors and what
was built on the console, screenshots it after some page time, and counts
coloured pixels. Not part of the package: only the tests (and a developer
looking at a replay) need a browser.
"""

import json
import os
import re
import shutil
import subprocess
import tempfile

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
// Reported every second from 1 s after load; the harness keeps the last.
window.addEventListener('load', () => setInterval(() => console.log(
  'DA-CHECK ' + JSON.stringify({
    canvases: document.querySelectorAll('canvas').length,
    legend: (document.getElementById('da-legend') || {}).textContent || '',
    readout: (document.getElementById('da-readout') || {}).textContent
      || ''})), 1000));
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
        # The tracking path: clearly blue.
        "blue": int(((b > r + 0.3) & (b > g + 0.15)).sum()),
        # The avoidance path: orange-red (echoes are purple).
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
        seen = [json.loads(c.replace('\\"', '"')) for c in checks]
        report.update(seen[-1])
        # Every readout the probe saw, in page order: how the replay's
        # clock moved (it runs on the page's frames, which a busy machine
        # delivers fewer of in the same virtual time).
        report["readouts"] = [s.get("readout", "") for s in seen]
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
