#!/usr/bin/env bash
# The throughput measurement of docs/notes/2026-12-14-batch-throughput.md
# ("A longer batch"), summed up in docs/batches.md ("Throughput"): one
# process, two plain processes side by side (no dask: the machine's own
# ceiling), and the dask engine with 2 workers, on the same 600 random
# worlds. Run it on an otherwise idle machine, from the repository root.
set -u
N=${1:-600}
R=".venv/bin/drake-adaptive random --quiet"
t() { local s=$(date +%s.%N); "$@" >/dev/null 2>&1; local e=$(date +%s.%N); echo "$e - $s" | bc; }
a=$(t $R -n "$N" --seed 6000 --workers 1)
b=$(t bash -c "$R -n $((N / 2)) --seed 6000 --workers 1 & $R -n $((N / 2)) --seed $((6000 + N / 2)) --workers 1; wait")
c=$(t $R -n "$N" --seed 6000 --workers 2)
echo "$N runs: one process $a s | two plain processes $b s | dask 2 workers $c s"
