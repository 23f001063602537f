"""Where an ``extended`` robot's time goes, per BARN world (issue 16):
ticks in each mode, ticks standing in tracking or avoidance, mean wheel
speed by mode, the pacing term that binds (``paced_step``'s terms before
its cos(turn) factor: v_max, the a·dt ramp, the stopping rule, the brake
for the object), the sharp-turn stops and the mean |turn| by mode; then
the totals (docs/planners.md, "Where the time goes").

    .venv/bin/python docs/speed_time.py 0:300:4 [FIELD=VALUE ...]

It wraps ``planners.extended.paced_step`` to watch its inputs and output
(the run is the same: the wrapper returns what paced_step returns); the
binding term is worked out again here from paced_step's formula, so a
change to that formula must be made here too.
"""
import collections
import json
import math
import os
import sys

import numpy as np

import drake_adaptive.planners.extended as ex
from drake_adaptive.benchmarks.barn_inputs import load_barn_inputs
from drake_adaptive.benchmarks.suites import suite_criteria
from drake_adaptive.engine.tasks import with_planner
from drake_adaptive.loop.simulate import simulate
from drake_adaptive.mode import Mode

PACED = (Mode.MOTION_TRACKING, Mode.OBSTACLE_AVOIDANCE)
counts = collections.Counter()
paced_step = ex.paced_step


def watched(pose, ranges, goal, mode, reference, **kw):
    speed, ref = paced_step(pose, ranges, goal, mode, reference, **kw)
    du, dv = reference[0] - pose[0], reference[1] - pose[1]
    if mode not in PACED or math.hypot(du, dv) < 1e-12:
        return speed, ref
    m = "track" if mode == Mode.MOTION_TRACKING else "avoid"
    turn = ex.wrap_angle(math.atan2(dv, du) - pose[2])
    dt, a = kw["dt"], kw["brake"]
    sweep = kw.get("turning", 0.0) * (dt + kw["moving"] / a)
    low, high = min(0.0, turn, sweep), max(0.0, turn, sweep)
    n = 1 + int((high - low) / math.radians(ex.TURN_SAMPLE_DEG))
    free = min(ex.free_distance(pose, ranges,
                                pose[2] + low + (high - low) * k / n,
                                kw["sonar"], kw["body"])
               for k in range(n + 1))
    room = 0.5 * (free - kw["margin"]) - max(kw["last_speed"],
                                             kw["moving"]) * dt
    terms = {"v_max": kw["v_max"], "ramp": kw["last_speed"] + a * dt,
             "stop": ex.stopping_speed(room, a, dt),
             "object": ex.stopping_speed(
                 ex.distance_to_object(pose, goal), a, dt)}
    counts[f"{m}_bind_{min(terms, key=terms.get)}"] += 1
    counts[f"{m}_paced"] += 1
    counts[f"{m}_turn_deg"] += abs(math.degrees(turn))
    if speed == 0.0 and abs(turn) > math.radians(ex.SHARP_TURN_DEG) and (
            kw["moving"] > ex.TURN_SPEED):
        counts["sharp_stops"] += 1
    return speed, ref


def main():
    ex.paced_step = watched
    spec = [int(x) for x in sys.argv[1].split(":")]
    worlds = range(*spec) if len(spec) > 1 else spec
    total = collections.Counter()
    for k in worlds:
        counts.clear()
        scenario, _ = load_barn_inputs(
            os.environ["BARN_DIR"], k, None,
            sys.argv[2:])
        scenario = with_planner(scenario, "extended")
        r = simulate(scenario, criteria=suite_criteria(scenario))
        modes, w = r.modes, r.wheel_velocities
        v = 0.5 * (w[:, 0] + w[:, 1])
        paced = (modes == int(Mode.MOTION_TRACKING)) | (
            modes == int(Mode.OBSTACLE_AVOIDANCE))
        row = dict(
            world=k, outcome=r.outcome, t=round(r.sim_time, 1),
            path=round(r.path_length, 2),
            track=int((modes == int(Mode.MOTION_TRACKING)).sum()),
            avoid=int((modes == int(Mode.OBSTACLE_AVOIDANCE)).sum()),
            spin=int(((modes == int(Mode.SELF_ROTATION_CW))
                      | (modes == int(Mode.SELF_ROTATION_CCW))).sum()),
            stand=int((paced & (np.abs(v) < 0.02)).sum()),
            v_track_sum=float(v[modes == int(Mode.MOTION_TRACKING)].sum()),
            v_avoid_sum=float(v[modes == int(Mode.OBSTACLE_AVOIDANCE)].sum()),
            **counts)
        print(json.dumps(row), flush=True)
        total.update({key: val for key, val in row.items()
                      if key != "world" and isinstance(val, (int, float))})
    summary = {key: round(val, 2) for key, val in total.items()}
    for m in ("track", "avoid"):
        if total[m]:
            summary[f"v_{m}"] = round(total[f"v_{m}_sum"] / total[m], 3)
        if total[f"{m}_paced"]:
            summary[f"{m}_mean_turn_deg"] = round(
                total[f"{m}_turn_deg"] / total[f"{m}_paced"], 1)
    print(json.dumps({"summary": summary}))


if __name__ == "__main__":
    main()
