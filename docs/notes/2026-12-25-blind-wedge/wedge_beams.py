"""Rule n (a probe, patched in at import): eq. (9) of ``extended`` reads
two virtual beams at ±70°, in the blind wedges between the ±50° and ±90°
cones, each at the nearer of its two neighbours' readings when both
have an echo. Import before running (suite_wedge.py does)."""
import dataclasses
import os

from drake_adaptive.planners import extended, paper

_original = paper.avoidance_heading
_PAPER = tuple(paper._PAPER_SONAR.angles_deg)
_ONLY_EXTENDED = os.environ.get("WEDGE_BEAMS_ALL", "") == ""


def _augmented(ranges, sonar):
    if tuple(sonar.angles_deg) != _PAPER:
        return ranges, sonar
    d_e = sonar.max_range
    r = list(ranges)
    left = min(r[0], r[1]) if max(r[0], r[1]) < d_e else d_e
    right = min(r[6], r[7]) if max(r[6], r[7]) < d_e else d_e
    ring = dataclasses.replace(
        sonar, angles_deg=[-90.0, -70.0, -50.0, -30.0, -10.0, 10.0, 30.0,
                           50.0, 70.0, 90.0])
    return [r[0], left] + r[1:7] + [right, r[7]], ring


def wedge_heading(theta, ranges, t_r, *, params, sonar):
    ranges, sonar = _augmented(ranges, sonar)
    return _original(theta, ranges, t_r, params=params, sonar=sonar)


extended.avoidance_heading = wedge_heading
if not _ONLY_EXTENDED:
    paper.avoidance_heading = wedge_heading
