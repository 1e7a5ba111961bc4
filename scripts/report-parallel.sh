#!/usr/bin/env bash
# `quadstep report` as N slices run by GNU parallel (Debian package `parallel`), then merged: the
# way to spread the suite over the cores of several machines that share this folder (parallel
# --sshlogin), or to keep each slice's output apart on one machine.
#   scripts/report-parallel.sh N OUT [report options ...]
# e.g. scripts/report-parallel.sh 4 out/report-full --seeds 1..20 --map exact,sensed
# Each slice runs with --jobs 1 (GNU parallel runs N slices at once; -q keeps each option one
# argument); slice I writes
# OUT/slices/I/bench.json, and `quadstep report --merge` builds OUT/report.md and
# OUT/report/index.html from them. Set QUADSTEP to the binary (default: build/bin/quadstep).
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: $0 N OUT [quadstep report options ...]" >&2
  exit 2
fi
N=$1
OUT=$2
shift 2
QUADSTEP=${QUADSTEP:-build/bin/quadstep}
command -v parallel > /dev/null || { echo "$0: GNU parallel is not installed (apt-get install parallel)" >&2; exit 2; }
mkdir -p "$OUT/slices"
# One slice per job; --halt now,fail=1 stops the others when a slice cannot run (bad input).
seq 1 "$N" | parallel -q -j "$N" --halt now,fail=1 --line-buffer --tagstring 'slice {}' \
  "$QUADSTEP" report "$@" --jobs 1 --shard {}/"$N" --out "$OUT/slices/{}"
slices=()
for i in $(seq 1 "$N"); do slices+=("$OUT/slices/$i/bench.json"); done
"$QUADSTEP" report --merge "${slices[@]}" --out "$OUT" "$@"
