"""Compares two `barn --json` outputs world by world, all fields but wall_time."""
import json, sys
def rows(p):
    out = {}
    for line in open(p):
        r = json.loads(line)
        out[r.get("world", "summary")] = r
    return out
a, b = rows(sys.argv[1]), rows(sys.argv[2])
drop = lambda r: {k: v for k, v in r.items() if k != "wall_time"}
bad = [w for w in a if drop(a[w]) != drop(b.get(w, {}))] + sorted(set(b) - set(a))
print(f"{len(a) - 1} worlds; rows differing but wall_time: {bad or 'none'}")
print("| world | outcome | sim_time | path_length | shortest_length | min_clearance | wall_time old / new |")
print("|---|---|---|---|---|---|---|")
for w in a:
    if w == "summary": continue
    x, y = a[w], b[w]
    print(f"| {w} | {x['outcome']} | {x['sim_time']} | {x['path_length']} | {x['shortest_length']} | {x['min_clearance']} | {x['wall_time']:.2f} / {y['wall_time']:.2f} |")
