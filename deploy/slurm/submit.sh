#!/bin/bash
# Submits a sharded taskmap sweep to Slurm: a job array with one shard per task
# (sweep.sbatch), and the merge (merge.sbatch), which starts once every task has ended and
# itself checks that every item is there.
#
#   SHARDS=8 bash deploy/slurm/submit.sh
#
# SHARDS (default 4) is the array's size. TASKMAP_SWEEP (default `table reuse --seeds 5`) is
# the sweep and its arguments, split at spaces: `table reuse …`, `ablate lock …` or
# `stress …`, without --jobs, --lines or --shard, which each task adds. CPUS_PER_TASK is each
# task's CPUs and its sweep's --jobs (default 4, or the CPUs of the smallest node when that has
# fewer: a task asking for more than any node has pends forever, reason PartitionConfig).
# TASKMAP_SWEEP_OUT (default out/sweep) is the folder, on a file system every node sees, for
# the shards' lines, the logs, the table and the plot; TASKMAP (default
# target/release/taskmap) the binary, built in this repository.
set -euo pipefail
cd "$(dirname "$0")/../.."
shards=${SHARDS:-4}
out=${TASKMAP_SWEEP_OUT:-out/sweep}
cpus=${CPUS_PER_TASK:-}
if [ -z "$cpus" ]; then
  # %c is the CPUs of a partition's nodes, the smallest with a `+` when they differ.
  smallest=$(sinfo --noheader --format=%c | tr -d + | sort -n | head -n 1)
  if [ -z "$smallest" ]; then
    echo "submit.sh: sinfo lists no nodes; set CPUS_PER_TASK" >&2
    exit 1
  fi
  cpus=$((smallest < 4 ? smallest : 4))
fi
mkdir -p "$out"
# The jobs get this environment (--export=ALL, whatever SBATCH_EXPORT says).
export TASKMAP_SWEEP_OUT=$out
export TASKMAP_SWEEP=${TASKMAP_SWEEP:-table reuse --seeds 5}
# taskmap takes the shard from SLURM_ARRAY_TASK_ID of SLURM_ARRAY_TASK_COUNT, so the array
# is numbered from 0.
array=$(sbatch --parsable --export=ALL --array="0-$((shards - 1))" --cpus-per-task="$cpus" \
  --output="$out/slurm-%A_%a.out" deploy/slurm/sweep.sbatch)
# --parsable prints JOBID or JOBID;CLUSTER.
array=${array%%;*}
# afterany, not afterok: a task that failed for good would leave an afterok merge pending
# forever (or cancelled, with DependencyParameters=kill_invalid_depend), and nobody told
# which items are missing; requeued tasks are waited for either way.
merge=$(sbatch --parsable --export=ALL --dependency="afterany:$array" \
  --output="$out/merge-%j.out" deploy/slurm/merge.sbatch)
merge=${merge%%;*}
echo "submitted: sweep $array ($shards tasks of $cpus CPUs, logs $out/slurm-${array}_I.out), merge $merge (log $out/merge-$merge.out, table $out/table.txt)"
