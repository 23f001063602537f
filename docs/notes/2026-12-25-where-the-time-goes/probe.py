"""Where the time goes: extended.paced_step wrapped, each tick counted by the bound that set its speed (docs/notes/2026-12-25-where-the-time-goes.md). Run as the CLI: python probe.py barn $BARN_DIR --worlds 0:300:12 --planner extended --workers 1 --json [--set robot.v_max=1.0]; the table goes to stderr."""
import collections, json, math, sys
import numpy as np
import drake_adaptive.planners.extended as ex
from drake_adaptive.mode import Mode
from drake_adaptive.params import wrap_angle
from drake_adaptive.planners.paper import distance_to_object

REC = collections.Counter()
SPD = collections.defaultdict(float)
orig = ex.paced_step

def probe(pose, ranges, goal, mode, reference, *, last_speed, moving, turning=0.0,
          v_max, brake, dt, margin, body, sonar, remembered=(), spread=0.0):
    out = orig(pose, ranges, goal, mode, reference, last_speed=last_speed, moving=moving,
               turning=turning, v_max=v_max, brake=brake, dt=dt, margin=margin, body=body,
               sonar=sonar, remembered=remembered, spread=spread)
    key = mode.name
    if mode in (Mode.MOTION_TRACKING, Mode.OBSTACLE_AVOIDANCE):
        du, dv = reference[0] - pose[0], reference[1] - pose[1]
        if math.hypot(du, dv) >= 1e-12:
            direction = math.atan2(dv, du)
            turn = wrap_angle(direction - pose[2])
            sweep = turning * (dt + moving / brake)
            low, high = min(0.0, turn, sweep), max(0.0, turn, sweep)
            count = 1 + int((high - low) / math.radians(ex.TURN_SAMPLE_DEG))
            free = ex._room.least_free(float(pose[0]), float(pose[1]), float(pose[2]), low, high, count,
                *ex._ring_args(ranges, sonar), float(body),
                np.asarray(remembered, dtype=float).reshape(-1, 2), float(spread))
            reserve = max(last_speed, moving) * dt
            room = 0.5 * (free - margin) - reserve
            terms = {"vmax": v_max, "ramp": last_speed + brake * dt,
                     "room": ex.stopping_speed(room, brake, dt),
                     "goal": ex.stopping_speed(distance_to_object(pose, goal), brake, dt)}
            b = min(terms, key=terms.get)
            if abs(turn) > math.radians(ex.SHARP_TURN_DEG) and moving > ex.TURN_SPEED:
                b = "sharp"
            elif math.cos(turn) < 0.9 and b in ("vmax", "ramp"):
                b = b + "+cos"
            key = f"{mode.name}:{b}"
    REC[key] += 1
    SPD[key] += out[0]
    return out
ex.paced_step = probe

from drake_adaptive.cli import main
rc = main(sys.argv[1:])
tot = sum(REC.values())
for k, n in REC.most_common():
    print(f"{k:40s} {n:7d} {100*n/tot:5.1f}%  mean speed {SPD[k]/n:.3f}", file=sys.stderr)
sys.exit(rc)
