"""Re-measures the sensitivity table of docs/design.md: each variant of the
defaults on the seven paper runs (outcomes, mode switches, time).

Run from any folder: .venv/bin/python docs/sensitivity.py
"""
from drake_adaptive import paper_scenarios, simulate
import numpy as np
def switches(modes): return int(np.sum(modes[1:] != modes[:-1]))
variants = {"default": {}, "one ray": dict(sonar__beam_width_deg=0.0, sonar__rays_per_beam=1),
            "d_e=0.35": dict(sonar__max_range=0.35), "d_e=1.0": dict(sonar__max_range=1.0),
            "d_s=0.15": dict(planner__d_s=0.15), "leave_margin=0": dict(planner__leave_margin=0.0)}
for label, kw in variants.items():
    out = []
    for sc in paper_scenarios():
        for k, v in kw.items():
            o, f = k.split("__"); setattr(getattr(sc, o), f, v)
        for i in range(len(sc.starts)):
            r = simulate(sc, i)
            out.append((r.outcome, round(r.sim_time), switches(r.modes)))
    print(f"{label:16s} reached {sum(o[0]=='reached' for o in out)}/7  switches {[o[2] for o in out]}  times {[o[1] for o in out]}  outcomes {[o[0] for o in out]}")
