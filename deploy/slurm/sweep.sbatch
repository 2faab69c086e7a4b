#!/bin/bash
# One shard of a taskmap sweep per task of a Slurm job array (submit.sh submits it with its
# merge, and sets --cpus-per-task). taskmap reads SLURM_ARRAY_TASK_ID and
# SLURM_ARRAY_TASK_COUNT: no --shard needed. TASKMAP_SWEEP is the sweep (default
# `table reuse --seeds 5`, see submit.sh); `e1 run` writes its own --log instead of --lines,
# so give it a line of its own: `e1 run --model M --log "$out/shard-$SLURM_ARRAY_TASK_ID.jsonl"`.
#SBATCH --job-name=taskmap-sweep
#SBATCH --array=0-3
#SBATCH --time=04:00:00
# Run again from the start after a node failure or `scontrol requeue` (also where the site's
# JobRequeue says otherwise); the lines file makes the run resume.
#SBATCH --requeue
# A requeued task appends to its log instead of overwriting the first run's.
#SBATCH --open-mode=append
set -euo pipefail
out=${TASKMAP_SWEEP_OUT:-out/sweep}
mkdir -p "$out"
read -ra sweep <<<"${TASKMAP_SWEEP:-table reuse --seeds 5}"
# A task that is run again (requeued, or resubmitted with the same folder) runs only the
# items its file does not hold yet. The shard exits 0 once its lines are written, whatever
# the runs' verdicts; non-zero (killed, or a usage error) leaves items the merge names.
"${TASKMAP:-target/release/taskmap}" "${sweep[@]}" --jobs "${SLURM_CPUS_PER_TASK:-1}" \
  --lines "$out/shard-$SLURM_ARRAY_TASK_ID.jsonl"
