#!/bin/bash
# The merge of a sharded taskmap sweep (submit.sh starts it after every shard succeeded):
# the table and plot of the whole sweep, exactly as one unsharded run prints them. It exits
# 1, as `table reuse` does, when not every run succeeded.
#SBATCH --job-name=taskmap-merge
#SBATCH --time=00:15:00
set -euo pipefail
out=${TASKMAP_SWEEP_OUT:-out/sweep}
"${TASKMAP:-target/release/taskmap}" merge "$out"/shard-*.jsonl --plot "$out/reuse.png" \
  | tee "$out/table.txt"
