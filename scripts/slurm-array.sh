#!/bin/bash
# A parameter sweep as a Slurm job array: array task K of N runs shard K/N of the plan into
# OUT/shard-K. A rerun of the same task (requeue, preemption, a time limit) resumes from the
# chunks it finished. Submit from the folder the plan path is relative to, with `multiaxle` on
# PATH on the nodes:
#
#   sbatch --array=1-16 scripts/slurm-array.sh [PLAN [OUT [SWEEP OPTIONS...]]]
#   # once every task is done (or as a job with --dependency=afterok:<array job id>):
#   multiaxle sweep merge OUT/shard-* --out OUT/all
#
# PLAN defaults to plans/mu-speed-mass.toml and OUT to results/mu-speed-mass; further
# arguments go to `multiaxle sweep` (e.g. --chunk-rows 200). The array must be 1-N: N, the
# number of shards, is the array's size. Options given to sbatch override the lines below.
#SBATCH --job-name=multiaxle-sweep
#SBATCH --array=1-16
#SBATCH --cpus-per-task=8
#SBATCH --time=02:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
set -euo pipefail

plan=${1:-plans/mu-speed-mass.toml}
out=${2:-results/mu-speed-mass}
shift $(($# < 2 ? $# : 2))

: "${SLURM_ARRAY_TASK_ID:?submit this script with sbatch --array=1-N}"
k=$SLURM_ARRAY_TASK_ID
n=$SLURM_ARRAY_TASK_COUNT
if [[ $SLURM_ARRAY_TASK_MIN != 1 || $SLURM_ARRAY_TASK_MAX != "$n" ]]; then
  echo "slurm-array.sh: the array must be 1-N (N shards), got" \
    "${SLURM_ARRAY_TASK_MIN}-${SLURM_ARRAY_TASK_MAX} with $n tasks" >&2
  exit 2
fi

echo "task $k/$n on $(hostname), attempt $((${SLURM_RESTART_COUNT:-0} + 1)): $plan -> $out/shard-$k"
srun multiaxle sweep "$plan" --shard "$k/$n" --jobs "${SLURM_CPUS_PER_TASK:-1}" \
  --out "$out/shard-$k" "$@"
