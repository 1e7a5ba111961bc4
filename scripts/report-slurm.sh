#!/usr/bin/env bash
# `quadstep report` on a Slurm cluster: a job array with one slice per task, then a merge job
# that waits for the array (afterok) and builds the report from the slices.
#   scripts/report-slurm.sh N OUT [report options ...]       (on the login node: submits both)
# e.g. scripts/report-slurm.sh 40 $SCRATCH/report --seeds 1..20 --map exact,sensed
# Each task runs `quadstep report --shard I/N --jobs $SLURM_CPUS_PER_TASK`; slice I writes
# OUT/slices/I/bench.json (OUT must be on a file system every node sees). Adjust the #SBATCH
# resources below to the cluster: a run takes 2-20 s of one core (docs/report.md). Set QUADSTEP to
# the binary (default: build/bin/quadstep, resolved to an absolute path here).
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: $0 N OUT [quadstep report options ...]" >&2
  exit 2
fi
N=$1
OUT=$(realpath -m "$2")
shift 2
QUADSTEP=$(realpath "${QUADSTEP:-build/bin/quadstep}")
mkdir -p "$OUT/slices" "$OUT/slurm"
opts=$(printf ' %q' "$@")
# The array: task I (1..N) runs slice I/N.
array=$(sbatch --parsable --array=1-"$N" --job-name=quadstep-report \
  --cpus-per-task=2 --time=01:00:00 --output="$OUT/slurm/slice-%a.out" \
  --wrap="$QUADSTEP report$opts --jobs \${SLURM_CPUS_PER_TASK:-1} --shard \${SLURM_ARRAY_TASK_ID}/$N --out $OUT/slices/\${SLURM_ARRAY_TASK_ID}")
# The merge, once every task succeeded.
slices=""
for i in $(seq 1 "$N"); do slices+=" $OUT/slices/$i/bench.json"; done
merge=$(sbatch --parsable --dependency=afterok:"$array" --job-name=quadstep-report-merge \
  --cpus-per-task=1 --time=00:20:00 --output="$OUT/slurm/merge.out" \
  --wrap="$QUADSTEP report --merge$slices --out $OUT$opts")
echo "submitted array $array ($N slices) and merge $merge; the report: $OUT/report/index.html"
