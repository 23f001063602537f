"""The planners' measurements (docs/planners.md, docs/notes/): one planner on one set of
worlds, in a small process pool.

    .venv/bin/python docs/planners_eval.py SET PLANNER [--idx A:B:C]
        [--set planner.FIELD=VALUE ...] [-j 2] [--out rows.json]

SET is ``barn`` (worlds K of the BARN folder $BARN_DIR, K from --idx),
``random`` (seeds from --idx) or ``paper`` (the 7 starts of the four paper
worlds, --idx 0:7). Prints the outcome counts, the share reached, the mean
path ratio (BARN: path / the dataset's reference length) or mean path (m),
and every run that did not reach.
"""
import argparse, json, math, multiprocessing as mp, os, pathlib, time

BARN_DIR = os.environ["BARN_DIR"]
SCENARIOS = pathlib.Path(__file__).resolve().parent.parent / "scenarios"

def load(kind_set, idx):
    if kind_set == "barn":
        from drake_adaptive.worlds.barn import load_barn_scenario
        return load_barn_scenario(BARN_DIR, idx)
    if kind_set == "random":
        from drake_adaptive.worlds.random_worlds import random_world
        return random_world(idx)
    if kind_set == "paper":
        import drake_adaptive as da, glob
        paths = sorted(glob.glob(str(SCENARIOS / "fig*.yaml")))
        jobs = []
        for p in paths:
            s = da.load_scenario(p)
            for k in range(len(s.starts)):
                jobs.append((s, k))
        return jobs[idx]

def run(task):
    kind_set, idx, planner, sets = task
    from drake_adaptive.loop.simulate import simulate
    sc = load(kind_set, idx)
    k = 0
    if isinstance(sc, tuple):
        sc, k = sc
    sc.planner_kind = planner
    for key, val in sets:
        grp, field = key.split(".")
        setattr(getattr(sc, grp), field, type(getattr(getattr(sc, grp), field))(val) if not isinstance(getattr(getattr(sc, grp), field), bool) else val in ("1", "true", "True"))
    t = time.perf_counter()
    try:
        r = simulate(sc, k)
        return dict(idx=idx, outcome=r.outcome, path=r.path_length, clear=r.min_clearance,
                    t=r.sim_time, wall=time.perf_counter() - t, reason=r.reason[:120])
    except (Exception, SystemExit) as e:
        import traceback
        return dict(idx=idx, outcome="error", reason=repr(e)[:300] + traceback.format_exc()[-400:])

if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("set"); ap.add_argument("planner")
    ap.add_argument("--idx", default="0:300:2")
    ap.add_argument("--set", dest="sets", action="append", default=[])
    ap.add_argument("-j", type=int, default=2)
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    lo, hi, st = (list(map(int, a.idx.split(":"))) + [1])[:3]
    idxs = list(range(lo, hi, st))
    sets = [tuple(s.split("=")) for s in a.sets]
    tasks = [(a.set, i, a.planner, sets) for i in idxs]
    t0 = time.time()
    rows = []
    with mp.Pool(a.j) as pool:
        for r in pool.imap_unordered(run, tasks):
            rows.append(r)
    rows.sort(key=lambda r: r["idx"])
    from collections import Counter
    c = Counter(r["outcome"] for r in rows)
    if a.set == "barn":
        from drake_adaptive.worlds.barn import reference_path_length
        for r in rows:
            ref = reference_path_length(BARN_DIR, r["idx"])
            r["ratio"] = r.get("path", math.nan) / ref
    ok = [r for r in rows if r["outcome"] == "reached"]
    mr = sum(r.get("ratio", r.get("path", 0)) for r in ok) / max(1, len(ok))
    print(f"{a.set} {a.planner} {a.sets} n={len(rows)} {dict(c)} reached={len(ok)/len(rows):.3f} mean_ratio_or_path={mr:.3f} wall={time.time()-t0:.0f}s")
    for r in rows:
        if r["outcome"] != "reached":
            print(f"  {r['idx']}: {r['outcome']} {r.get('reason','')}")
    if a.out:
        json.dump(rows, open(a.out, "w"))
