"""navground HL with its wheels' acceleration bounded as ours are, on BARN
worlds: how fast the peer arrives with our motor (docs/planners.md,
"Where `extended` stands"). One JSON row a run on standard output, the
columns of ``drake-adaptive barn --json``.

    .venv/bin/python docs/peer_accel.py DIR 0:300:4 [A] [FIELD=VALUE ...]

A (m/s², default 1): navground's ``LimitAcceleration`` modulation with
``max_acceleration`` A and ``max_angular_acceleration`` A/b (b the half
axle: a wheel's change of speed over b), 0 for none (the peer as
``compare`` runs it). FIELD=VALUE: scenario overrides, as ``--set``
(e.g. ``robot.v_max=1.0``). Reachability is decided for each world first,
as ``barn`` does.
"""
import json
import sys

from navground import core

from drake_adaptive.benchmarks import peers
from drake_adaptive.benchmarks.barn_inputs import load_barn_inputs
from drake_adaptive.benchmarks.reach_cache import reach_of
from drake_adaptive.loop.rows import BENCHMARK_COLUMNS


def main(folder, worlds, accel=1.0, *overrides):
    accel = float(accel)
    plain = peers._agent

    def bounded(behavior, scenario, start, goal):
        agent = plain(behavior, scenario, start, goal)
        if accel > 0.0:
            limit = core.BehaviorModulation.make_type("LimitAcceleration")
            limit.max_acceleration = accel
            limit.max_angular_acceleration = accel / scenario.robot.half_axle
            agent.behavior.add_modulation(limit)
        return agent
    peers._agent = bounded
    start, stop, step = map(int, worlds.split(":"))
    for k in range(start, stop, step):
        answer = reach_of(load_barn_inputs(folder, k, None, overrides)[0],
                          None)
        reach = {"reachable": answer.reachable, "certain": answer.certain,
                 "shortest_length": answer.path_length}
        row = peers.run_barn_peer(folder, k, "navground-hl", None,
                                  overrides, True, reach)
        print(json.dumps(row.as_dict(BENCHMARK_COLUMNS)), flush=True)


if __name__ == "__main__":
    main(*sys.argv[1:])
