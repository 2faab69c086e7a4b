#!/bin/bash
# Submits a sharded taskmap sweep to Slurm: a job array with one shard per task
# (sweep.sbatch), and the merge (merge.sbatch), which starts once every task has succeeded.
#
#   SHARDS=8 bash deploy/slurm/submit.sh
#
# SHARDS (default 4) is the array's size; TASKMAP_SWEEP_OUT (default out/sweep) the folder,
# on a file system every node sees, for the shards' lines, the logs, the table and the plot;
# TASKMAP (default target/release/taskmap) the binary, built in this repository.
set -euo pipefail
cd "$(dirname "$0")/../.."
shards=${SHARDS:-4}
out=${TASKMAP_SWEEP_OUT:-out/sweep}
mkdir -p "$out"
# sbatch passes the environment on to the jobs.
export TASKMAP_SWEEP_OUT=$out
# taskmap takes the shard from SLURM_ARRAY_TASK_ID of SLURM_ARRAY_TASK_COUNT, so the array
# is numbered from 0.
array=$(sbatch --parsable --array="0-$((shards - 1))" --output="$out/slurm-%A_%a.out" \
  deploy/slurm/sweep.sbatch)
# --parsable prints JOBID or JOBID;CLUSTER.
sbatch --dependency="afterok:${array%%;*}" --output="$out/merge-%j.out" deploy/slurm/merge.sbatch
