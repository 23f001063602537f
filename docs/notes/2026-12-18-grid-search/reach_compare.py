"""Old vs new reachability table (JSON lines of reach_table.py) as markdown."""
import json, sys
old = {(r["world"], r["body"]): r for r in map(json.loads, open(sys.argv[1]))}
new = {(r["world"], r["body"]): r for r in map(json.loads, open(sys.argv[2]))}
fields = ("reachable", "optimistic", "certain", "resolution", "length", "error")
diff = [k for k in old if any(old[k].get(f) != new[k].get(f) for f in fields)]
print(f"{len(old)} answers old, {len(new)} new; differing in any of {', '.join(fields)}: {diff or 'none'}\n")
print("| world | body (m) | reachable old / new | certain old / new | h (m) | shortest length (m), old | new |")
print("|---|---|---|---|---|---|---|")
for k in sorted(old, key=lambda k: (k[1], k[0])):
    a, b = old[k], new[k]
    print(f"| {k[0]} | {k[1]} | {a['reachable']} / {b['reachable']} | {a['certain']} / {b['certain']} | {a['resolution']} | {a['length']} | {b['length']} |")
