#!/bin/bash
# Interleaved timing of any number of pardem-mpi binaries on one job (tools/bench/ab.sh does two):
# each repeat runs every binary once, in order; then min / median / max of the `pair`,
# `integrate` and `neighbors` seconds (the run's own breakdown) and of the step loop's wall time per binary. The
# machine is shared: compare these, never single runs.
# usage: tools/bench/abn.sh REPEATS JOB RANKS BIN...
set -euo pipefail
[[ $# -ge 4 ]] || { echo "usage: tools/bench/abn.sh REPEATS JOB RANKS BIN..." >&2; exit 2; }
reps=$1; job=$(realpath "$2"); ranks=$3; shift 3
source "$(dirname "$0")/../mpi-env.sh"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cd "$(dirname "$job")"
for r in $(seq "$reps"); do
  for b in "$@"; do
    rm -rf "$out/run"  # (a run refuses a folder with another run's outputs)
    log=$(mpirun -np "$ranks" "$b" "$job" --output "$out/run" 2>&1)
    pair=$(grep -o "pair [0-9.]*/" <<<"$log" | head -1 | tr -d / | awk '{print $2}')
    integ=$(grep -o "integrate [0-9.]*/" <<<"$log" | head -1 | tr -d / | awk '{print $2}')
    nbr=$(grep -o "neighbors [0-9.]*/" <<<"$log" | head -1 | tr -d / | awk '{print $2}')
    total=$(grep -o "done: [0-9]* steps in [0-9.]* s wall," <<<"$log" | awk '{print $5}')  # (the run's line, not a phase's)
    echo "$b pair $pair total $total integrate $integ neighbors $nbr load $(cut -d' ' -f1 /proc/loadavg)" |
      tee -a "$out/all"
  done
done
for b in "$@"; do
  for f in 3 5 7 9; do
    grep "^$b " "$out/all" | awk -v f=$f '{print $f}' | sort -n |
      awk -v n="$(basename "$b")" -v f=$f '{v[NR]=$1} END{printf "%s %s: min %s median %s max %s (%d runs)\n",
        n, (f == 3 ? "pair" : f == 5 ? "total" : f == 7 ? "integrate" : "neighbors"), v[1], v[int((NR+1)/2)], v[NR], NR}'
  done
done
