#!/bin/bash
# A/B timing of two pardem-mpi binaries on one job, interleaved (the machine is shared: compare
# min / median of several runs, never one). Prints each run's total, pair and integrate seconds
# (the run's own breakdown) and a min / median / max summary per binary.
# usage: tools/bench/ab.sh BIN_A BIN_B REPEATS JOB [RANKS]
#   e.g. JOB = the bench.toml that tools/bench/peers.py writes under its --work scene directory.
set -euo pipefail
[[ $# -ge 4 ]] || { echo "usage: tools/bench/ab.sh BIN_A BIN_B REPEATS JOB [RANKS]" >&2; exit 2; }
a=$(realpath "$1"); b=$(realpath "$2"); repeats=$3; job=$(realpath "$4"); ranks=${5:-1}
source "$(dirname "$0")/../mpi-env.sh"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cd "$(dirname "$job")"
for r in $(seq "$repeats"); do
  for bin in "$a" "$b"; do
    rm -rf "$out/run"  # (a run refuses a folder with another run's outputs)
    log=$(mpirun -np "$ranks" "$bin" "$job" --output "$out/run" 2>&1)
    total=$(grep -o "done: [0-9]* steps in [0-9.]* s wall," <<<"$log" | awk '{print $5}')  # (the run's line, not a phase's)
    pair=$(grep -o "pair [0-9.]*/" <<<"$log" | head -1 | tr -d / | awk '{print $2}')
    integ=$(grep -o "integrate [0-9.]*/" <<<"$log" | head -1 | tr -d / | awk '{print $2}')
    echo "$bin total $total pair $pair integrate $integ" | tee -a "$out/all"
  done
done
for bin in "$a" "$b"; do
  for field in 3 5 7; do
    grep "^$bin " "$out/all" | awk -v f=$field '{print $f}' | sort -n |
      awk -v name="$(basename "$bin")" -v f=$field 'BEGIN{split("x x total x pair x integrate",n," ")}
        {v[NR]=$1} END{printf "%s %s: min %s median %s max %s\n", name, n[f], v[1], v[int((NR+1)/2)], v[NR]}'
  done
done
