#!/bin/bash
# Runs the sharded sweep of sweep-job.yaml on the cluster kubectl points at, then its merge,
# and prints the table: bash deploy/kubernetes/run.sh
set -euo pipefail
cd "$(dirname "$0")"
kubectl apply -f sweep-job.yaml
kubectl wait --for=condition=complete --timeout=24h job/taskmap-reuse
kubectl apply -f merge-job.yaml
kubectl logs --follow --pod-running-timeout=10m job/taskmap-reuse-merge
# The merge fails, as `table reuse` does, when not every run succeeded.
kubectl wait --for=condition=complete --timeout=2m job/taskmap-reuse-merge
