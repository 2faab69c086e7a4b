#!/bin/bash
# The merge of a sharded taskmap sweep (submit.sh starts it once every task of the array has
# ended, succeeded or not): the table and plot of the whole sweep, exactly as one unsharded
# run prints them, in table.txt and plot.png. It exits as that run does (1 when not every run
# succeeded), or 2 naming the items no shard's file holds (a task that failed for good; its
# log is slurm-ARRAY_I.out), with table.txt left empty.
#SBATCH --job-name=taskmap-merge
#SBATCH --time=00:15:00
set -euo pipefail
out=${TASKMAP_SWEEP_OUT:-out/sweep}
"${TASKMAP:-target/release/taskmap}" merge "$out" --plot "$out/plot.png" | tee "$out/table.txt"
