#!/usr/bin/env bash
# A Slurm array job: task I of N renders shard I/N of the batch; together the tasks
# render every job exactly once. Submit from the repository root, on a filesystem every
# node shares; Slurm opens the --output log before the script runs, so make its folder:
#   mkdir -p out/batch && sbatch --array=0-7 examples/batch/slurm.sh
# Indices start at 0 with none missing (the shard count is SLURM_ARRAY_TASK_COUNT).
# Re-submitting the same array after a failure or an scancel renders only what is
# missing or changed (--resume). scripts/farm_test.sh runs this on a one-node cluster.
#SBATCH --job-name=shade-batch
#SBATCH --cpus-per-task=2
#SBATCH --output=out/batch/slurm-%A_%a.log
set -euo pipefail
mkdir -p out/batch
build/bin/shade batch examples/batch/jobs.yaml --resume \
  --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}" \
  --threads "${SLURM_CPUS_PER_TASK:-0}" \
  --log "out/batch/log-${SLURM_ARRAY_TASK_ID}.jsonl"
