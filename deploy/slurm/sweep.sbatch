#!/bin/bash
# One shard of a taskmap sweep per task of a Slurm job array (submit.sh submits it with its
# merge). taskmap reads SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT: no --shard needed.
# Another sweep goes the same way: `ablate lock --seeds 5 --lines …`, or
# `e1 run --model M --log "$out/shard-$SLURM_ARRAY_TASK_ID.jsonl"` (its log is its lines).
#SBATCH --job-name=taskmap-sweep
#SBATCH --array=0-3
#SBATCH --cpus-per-task=4
#SBATCH --time=04:00:00
set -euo pipefail
out=${TASKMAP_SWEEP_OUT:-out/sweep}
mkdir -p "$out"
# A task that is run again (requeued, or resubmitted with the same folder) runs only the
# items its file does not hold yet. The shard exits 0 once its lines are written, whatever
# the runs' verdicts, so the merge's afterok waits only for the work to be done.
"${TASKMAP:-target/release/taskmap}" table reuse --seeds 5 --jobs "${SLURM_CPUS_PER_TASK:-1}" \
  --lines "$out/shard-$SLURM_ARRAY_TASK_ID.jsonl"
